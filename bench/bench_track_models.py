"""Compare rigid track, co-running sleeper and flexible track (seed 7.4, Table 7-3).

The Table 6-1 wheelset at 70 km/h for 2.5 s (output 4 kHz, as seed 7.4) on vertical
equal-energy white noise (seed Figure 6-11, the same sample under both rails) on

* a rigid track (``wheelset_flexible_track`` with ``track.kind: rigid``),
* the co-running sleeper of seed Table 7-2 (``wheelset_cosleeper``,
  config/wheelset_table7_2.yaml),
* the flexible track of seed Table 7-1 (``wheelset_flexible_track``, 60 m of beam rails on 99
  sleepers, config/wheelset_flexible_track.yaml).

Prints the computing time per simulated second (the first run of each model, which includes
the numba compilation, is a warm-up and not timed), and from the normal-force and
lateral-creepage spectra of wheel 1L the P2 peak (largest line in 30-60 Hz) and the line at the
sleeper passing frequency V / 0.6 m (32.4 Hz).

Usage: ``python bench/bench_track_models.py [--duration 2.5] [--seed 3]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.signal import welch

from polywear_ros.physics.dynamics import load_model, simulate
from polywear_ros.physics.excitation.samples import equal_energy_white_noise
from polywear_ros.physics.excitation.track import track_from_profiles

ROOT = Path(__file__).resolve().parents[1]
SPEED = 70 / 3.6
RATE = 4000.0
SETTLE = 0.25


def main() -> None:
    """Run the three tracks and print a Table 7-3-like summary."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=2.5, help="simulated time (s)")
    parser.add_argument("--seed", type=int, default=3, help="white-noise seed")
    args = parser.parse_args()
    flexible = load_model(ROOT / "config" / "wheelset_flexible_track.yaml")
    models = {
        "rigid track": flexible.with_parameters(track__kind="rigid"),
        "co-running sleeper (Table 7-2)": load_model(ROOT / "config" / "wheelset_table7_2.yaml"),
        "flexible track (Table 7-1)": flexible,
    }
    wn = equal_energy_white_noise(SPEED * args.duration + 2.0, 0.01, args.seed)
    track = track_from_profiles(
        wn.distance_m, vertical_left_m=wn.value_m, vertical_right_m=wn.value_m
    )
    f_sleeper = SPEED / flexible.parameters["sleeper.spacing_m"]
    print(
        f"70 km/h, {args.duration} s simulated, dt 1e-4 s, output {RATE:g} Hz; flexible "
        f"track {flexible.beam_length_m:g} m, {flexible.n_sleepers} sleepers, "
        f"{flexible.n_vertical_modes} vertical + {flexible.n_lateral_modes} lateral modes per "
        f"rail, {flexible.n_state} states; sleeper passing V/a = {f_sleeper:.2f} Hz"
    )
    rows = []
    for label, model in models.items():
        simulate(model, SPEED, SPEED * 0.05, output_rate_hz=RATE)  # compile (not timed)
        t0 = time.perf_counter()
        r = simulate(model, SPEED, SPEED * args.duration, irregularity=track, output_rate_hz=RATE)
        cpu = time.perf_counter() - t0
        sel = r.time_s >= SETTLE
        c = r.contact["1L"]
        out = [label, cpu, cpu / args.duration]
        for x in (c.normal_force_n[sel], c.creepage_lateral[sel]):
            f, pxx = welch(x - x.mean(), fs=RATE, nperseg=int(RATE))  # 1 Hz lines
            amp = np.sqrt(pxx)
            top = int(np.argmax(np.where((f >= 20.0) & (f <= 1000.0), amp, 0.0)))
            k = int(np.argmax(np.where((f >= 30.0) & (f <= 60.0), amp, 0.0)))
            ks = int(np.argmin(np.abs(f - f_sleeper)))
            median = float(np.median(amp[(f > 20) & (f < 80)]))
            ratio = amp[ks] / median if median > 0 else float("nan")
            out += [f[top], f[k], amp[k], amp[ks], ratio]
        rows.append(out)
    ref = rows[-1][1]
    print(
        f"{'track':31s} {'CPU s':>6s} {'s/sim s':>7s} {'ratio':>6s} | N: {'top':>5s} "
        f"{'P2':>5s} {'amp':>7s} {'@V/a':>7s} {'/med':>5s} | xi_y: {'top':>5s} {'P2':>5s} "
        f"{'amp':>7s} {'@V/a':>7s} {'/med':>5s}"
    )
    for row in rows:
        print(
            f"{row[0]:31s} {row[1]:6.2f} {row[2]:7.3f} {row[1] / ref:6.1%} | "
            f"   {row[3]:5.0f} {row[4]:5.0f} {row[5]:7.3g} {row[6]:7.3g} {row[7]:5.1f} | "
            f"      {row[8]:5.0f} {row[9]:5.0f} {row[10]:7.3g} {row[11]:7.3g} {row[12]:5.1f}"
        )
    print(
        "top: largest line in 20-1000 Hz; P2: largest line in 30-60 Hz; amp, @V/a: Welch "
        "amplitude sqrt(PSD) (N/sqrt(Hz), 1/sqrt(Hz)) there and at the sleeper passing "
        "frequency; /med: the V/a line over the median line in 20-80 Hz (a sleeper passing "
        "peak stands above 1; nan where the response is zero by symmetry)"
    )
    print(
        "seed Table 7-3 (Simpack, locomotive, 2.5 s): rigid 0:03:26 (10 %), co-sleeper "
        "0:06:13 (19 %), beam 0:33:35 (reference), 3D rail 1:44:23 (310 %)"
    )


if __name__ == "__main__":
    main()
