"""Held-out check of the widened calibration covariance (issue 12 item 3, docs/decisions.md D44).

Scenarios of seed 4242 (drawn as the acceptance's, :func:`~polywear_ros.programs.studies.
calibration_study.draw_scenarios`, but not those 20): each is generated and calibrated as in
the acceptance; per identified parameter the table gives the error of ln(value) against the
generator, the fit's 1-sigma (s^2 (J^T J)^-1) and the widened one
(:func:`~polywear_ros.programs.monitoring.calibrate.widened_covariance`), and |error| / sigma
for both. An honest 1-sigma gives a median |error| / sigma near 0.67 (a normal's) and few
above 2. D44 quotes the first run of 12 scenarios.

Run: ``source tools/env.sh && python bench/bench_interval_heldout.py [n_scenarios]``
"""

from __future__ import annotations

import math
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from polywear_ros.physics.dynamics import load_model  # noqa: E402
from polywear_ros.physics.excitation.roughness import iso3095_spectrum  # noqa: E402
from polywear_ros.programs.monitoring.calibrate import (  # noqa: E402
    calibrate_frf,
    widened_covariance,
)
from polywear_ros.programs.monitoring.channels import default_wheel_of_channel  # noqa: E402
from polywear_ros.programs.studies.calibration_study import (  # noqa: E402
    draw_scenarios,
    perturbed_model_document,
)
from polywear_ros.programs.studies.demo_data import (  # noqa: E402
    DemoBagConfig,
    acquisition_chain,
    simulate_channels,
    wheel_profiles,
)

HELD_OUT_SEED = 4242
MODEL = ROOT / "config" / "locomotive.yaml"


def main(n: int) -> None:
    """Calibrate ``n`` held-out scenarios and print the table (module docstring)."""
    base = yaml.safe_load(MODEL.read_text(encoding="utf-8"))
    nominal = load_model(MODEL)
    z_fit: dict[str, list[float]] = {}
    z_wide: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for sc in draw_scenarios(n, HELD_OUT_SEED, prefix="h"):
            gen_path = Path(tmp) / f"{sc.name}.yaml"
            gen_path.write_text(yaml.safe_dump(perturbed_model_document(base, sc)))
            gen = load_model(gen_path)
            cfg = replace(
                DemoBagConfig(),
                model_config=str(gen_path),
                duration_s=sc.duration_s,
                speed_kmh=sc.speed_kmh,
                polygon_wheels=(f"{sc.polygon_axle}L", f"{sc.polygon_axle}R"),
                polygon_dominant_order=sc.dominant_order,
                polygon_orders=(float(max(2, sc.dominant_order - 3)), float(sc.dominant_order + 3)),
                polygon_runout_m=sc.runout_m,
                seed=sc.seed,
                track_seed=sc.seed + 1,
                rail_roughness="iso3095",
                rail_roughness_offset_db=sc.roughness_offset_db,
            )
            run = simulate_channels(
                cfg, gen, wheel_profiles(cfg, tuple(gen.wheel_ids)), progress=False
            )
            data = acquisition_chain(run.data, cfg, np.random.default_rng([sc.seed, 1]))
            rows = [
                (i, w) for i, c in enumerate(run.channels) if (w := default_wheel_of_channel(c))
            ]
            res = calibrate_frf(
                np.asarray(data, dtype=np.float64)[[i for i, _ in rows]], cfg.sample_rate_hz,
                cfg.speed_mps, [w for _, w in rows], nominal, spectrum=iso3095_spectrum(0.0),
            )  # fmt: skip
            wide, factor = widened_covariance(res)
            items = gen.rebuild_items()
            for i, p in enumerate(res.parameters):
                err = math.log(p.value / float(items[p.name]))
                s_fit, s_wide = math.sqrt(res.covariance[i, i]), math.sqrt(wide[i, i])
                z_fit.setdefault(p.name, []).append(abs(err) / s_fit)
                z_wide.setdefault(p.name, []).append(abs(err) / s_wide)
                print(
                    f"{sc.name} {p.name:14s} error {err * 100:+6.2f} %, 1-sigma fit "
                    f"{s_fit * 100:5.2f} % widened {s_wide * 100:5.2f} % "
                    f"(x{math.sqrt(factor):.1f}), |error|/sigma {abs(err) / s_fit:5.2f} -> "
                    f"{abs(err) / s_wide:5.2f}",
                    flush=True,
                )
    for name, fit in z_fit.items():
        a, b = np.array(fit), np.array(z_wide[name])
        print(
            f"{name}: median |error|/sigma {np.median(a):.2f} (fit) -> {np.median(b):.2f} "
            f"(widened); above 2: {int((a > 2).sum())} -> {int((b > 2).sum())} of {a.size}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 12)
