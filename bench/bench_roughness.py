"""Rail roughness: synthesis time and the generated one-third octave spectrum (issue 12 item 1).

Times :func:`polywear_ros.physics.excitation.roughness.rail_roughness` for 1 km of both rails at
1 mm spacing (the ISO 3095 bands 0.4 m .. 0.01 m, unfiltered and with the contact filter,
periodic over its n = 1000001 points and on the fast FFT length),
and :func:`~polywear_ros.physics.excitation.roughness.add_rail_roughness` on a 1 km FRA 5 track
(0.05 m grid); the best of ``--repeat`` runs. Then analyses the generated left rail into
one-third octave bands (FFT band integration with a Hann window, as for a measured record) and
plots it against the requested ISO 3095 limit + offset, for the offsets ``--offsets``, with
the contact-filtered rail and the filter's transfer 20 log10 |2 J1(ka)/(ka)| at a = 8.6 mm.

Usage: ``python bench/bench_roughness.py [--figure docs/figures/rail_roughness.png]
[--offsets 0 10] [--repeat 3] [--seed 1]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from polywear_ros.physics.excitation import roughness as rg
from polywear_ros.physics.excitation.track import track_irregularity
from polywear_ros.programs.report import new_figure

ROOT = Path(__file__).resolve().parents[1]
LENGTH_M = 1000.0
DX = 0.001
A = rg.DEFAULT_CONTACT_SEMI_LENGTH_M


def _best(repeat: int, run: object) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run()  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    """Time the synthesis and write the spectrum figure."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--figure", type=Path, default=ROOT / "out" / "rail_roughness.png")
    parser.add_argument("--offsets", type=float, nargs="+", default=[0.0, 10.0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    spec0 = rg.iso3095_spectrum(0.0)
    raw_s = _best(args.repeat, lambda: rg.rail_roughness(spec0, LENGTH_M, DX, args.seed))
    filt_s = _best(
        args.repeat,
        lambda: rg.rail_roughness(spec0, LENGTH_M, DX, args.seed, contact_semi_length_m=A),
    )
    fast_s = _best(
        args.repeat,
        lambda: rg.rail_roughness(
            spec0, LENGTH_M, DX, args.seed, contact_semi_length_m=A, periodic=False
        ),
    )
    track = track_irregularity("fra5", LENGTH_M, 0.05, seed=args.seed)
    add_s = _best(args.repeat, lambda: rg.add_rail_roughness(track, spec0, args.seed, spacing_m=DX))
    n = int(LENGTH_M / DX) + 1
    print(f"rail_roughness, 1 km x 2 rails at 1 mm ({n} points each), 17 bands 0.4-0.01 m:")
    print(
        f"  periodic over n (exact levels): unfiltered {raw_s * 1e3:.0f} ms, contact-filtered "
        f"{filt_s * 1e3:.0f} ms; fast FFT length, contact-filtered {fast_s * 1e3:.0f} ms"
    )
    print(f"add_rail_roughness onto a 1 km FRA 5 track (0.05 m -> 1 mm): {add_s * 1e3:.0f} ms")

    fig = new_figure(8.0, 5.0)
    ax = fig.add_subplot(1, 1, 1)
    worst = 0.0
    for offset in args.offsets:
        spec = rg.iso3095_spectrum(offset)
        rails = rg.rail_roughness(spec, LENGTH_M, DX, args.seed)
        filt = rg.rail_roughness(spec, LENGTH_M, DX, args.seed, contact_semi_length_m=A)
        got = rg.profile_band_levels(rails.left_m, DX).within((0.01, 0.4))
        got_f = rg.profile_band_levels(filt.left_m, DX).within((0.01, 0.4))
        err = np.asarray(got.level_db) - np.asarray(spec.level_db)
        worst = max(worst, float(np.max(np.abs(err))))
        print(
            f"ISO 3095 + {offset:g} dB: generated - requested per band (Hann, 1 km): "
            f"{np.round(err, 2).tolist()} dB"
        )
        wl = spec.centre_wavelength_m * 100.0
        ax.plot(wl, spec.level_db, "k-", lw=1.2, label=f"requested: ISO 3095 + {offset:g} dB")
        ax.plot(wl, got.level_db, "o", ms=5, mfc="none", label=f"generated (+{offset:g} dB)")
        ax.plot(wl, got_f.level_db, "s", ms=4, label=f"contact-filtered (+{offset:g} dB)")
    print(f"largest |generated - requested|: {worst:.2f} dB")
    wl = np.geomspace(1.0, 40.0, 200)
    h = np.abs(rg.contact_filter_transfer(wl / 100.0, A))
    ax.plot(
        wl,
        20 * np.log10(np.maximum(h, 1e-3)) - 20.0,
        ":",
        color="grey",
        label="contact filter 20 log10|H| - 20 dB (a = 8.6 mm)",
    )
    ax.set_xscale("log")
    ticks = [40, 20, 10, 5, 2, 1]
    ax.set_xticks(ticks, [str(t) for t in ticks])
    ax.invert_xaxis()
    ax.set_xlabel("wavelength (cm), one-third octave band centre")
    ax.set_ylabel("roughness level (dB re 1 um)")
    ax.set_title(f"Rail roughness: 1 km at 1 mm, left rail, seed {args.seed}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    args.figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.figure, dpi=110)
    print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
