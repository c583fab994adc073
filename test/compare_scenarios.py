"""Random perturbed scenarios of the comparison acceptance (issue 12 item 4; docs/decisions.md D41).

Every scenario draws, from its own seed (seeds fixed before any result was seen, not tuned):

- the generating model: config/locomotive.yaml with the track's vertical stiffness ``kz_npm``
  and damping ``cz_nspm`` and the primary suspension's vertical stiffness ``kz_npm`` and
  damping ``cz_nspm`` each times an independent factor uniform in [0.7, 1.3], written to a
  temporary yaml that is the generator's ``model_config``;
- the rail roughness, the ISO 3095 limit + U(0, 10) dB;
- the speed, U(50, 120) km/h;
- the polygon: one or two wheels of one random axle, dominant order U{8..30}, orders
  dominant +- 3, run-out U(0.1, 0.4) mm; the other wheels are the generator's healthy wheels
  (0.02 mm run-out, orders 1-40);
- the track and noise seeds.

The generator is the demo-bag generator's simulation and acquisition chain
(:func:`~polywear_ros.programs.studies.demo_data.simulate_channels`,
:func:`~polywear_ros.programs.studies.demo_data.acquisition_chain`), so the data are the same as
a written bag's. The monitor's reference (its own, unperturbed model) never sees these values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from polywear_ros.physics.dynamics import load_model
from polywear_ros.programs.studies.demo_data import (
    DemoBagConfig,
    acquisition_chain,
    rolling_profiles,
    simulate_channels,
    wheel_profiles,
)

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "config" / "locomotive.yaml"
#: Scenario seeds of D41 (the acceptance's first set): D41 developed the reference on them and
#: D46 set its thresholds from their healthy channels.
SCENARIO_SEEDS = tuple(range(1201, 1221))
#: Fresh seeds for D46's rule, never run before the rule was committed (same ranges).
NEW_SEEDS = tuple(range(20261219, 20261249))
DURATION_S = 4.0
PERTURBED = (
    ("track", "kz_npm"),
    ("track", "cz_nspm"),
    ("primary", "kz_npm"),
    ("primary", "cz_nspm"),
)


@dataclass(frozen=True)
class Scenario:
    """One drawn scenario (module docstring)."""

    seed: int
    factors: dict[str, float]
    roughness_offset_db: float
    speed_kmh: float
    polygon_wheels: tuple[str, ...]
    polygon_order: int
    polygon_runout_m: float


def draw(seed: int) -> Scenario:
    """The scenario of ``seed``."""
    rng = np.random.default_rng([seed, 12])
    factors = {f"{a}.{b}": float(rng.uniform(0.7, 1.3)) for a, b in PERTURBED}
    offset = float(rng.uniform(0.0, 10.0))
    speed = float(rng.uniform(50.0, 120.0))
    axle = int(rng.integers(1, 5))
    sides = ("L", "R", "LR")[int(rng.integers(0, 3))]
    order = int(rng.integers(8, 31))
    runout = float(rng.uniform(1.0e-4, 4.0e-4))
    return Scenario(seed, factors, offset, speed, tuple(f"{axle}{s}" for s in sides), order, runout)


def perturbed_model_file(scn: Scenario, folder: Path) -> Path:
    """config/locomotive.yaml with the scenario's factors, written to ``folder``."""
    doc = yaml.safe_load(MODEL.read_text(encoding="utf-8"))
    found: set[str] = set()

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            for section, key in PERTURBED:
                sub = node.get(section)
                if isinstance(sub, dict) and key in sub:
                    sub[key] = float(sub[key]) * scn.factors[f"{section}.{key}"]
                    found.add(f"{section}.{key}")
            for value in node.values():
                if isinstance(value, dict | list):
                    walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(doc)
    assert found == {f"{a}.{b}" for a, b in PERTURBED}, found
    path = folder / f"locomotive_scenario_{scn.seed}.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def channel_of(wheel: str) -> str:
    """Axle-box channel of a wheel id (``2L`` -> ``axle2_left_z``)."""
    return f"axle{wheel[:-1]}_{'left' if wheel[-1] == 'L' else 'right'}_z"


def generate(scn: Scenario, folder: Path) -> tuple[tuple[str, ...], np.ndarray, DemoBagConfig]:
    """The scenario's measured channels at 5 kHz, shape (channels, n), and the config."""
    model_file = perturbed_model_file(scn, folder)
    v = scn.speed_kmh / 3.6
    o = scn.polygon_order
    cfg = DemoBagConfig.from_params(
        {
            "model_config": str(model_file),
            "duration_s": DURATION_S,
            "speed_kmh": scn.speed_kmh,
            "track_seed": scn.seed,
            "track_length_m": 20.0 + v * DURATION_S + 20.0,
            "polygon_wheels": list(scn.polygon_wheels),
            "polygon_dominant_order": o,
            "polygon_orders": [max(1, o - 3), o + 3],
            "polygon_runout_m": scn.polygon_runout_m,
            "seed": scn.seed,
            "rail_roughness": "iso3095",
            "rail_roughness_offset_db": scn.roughness_offset_db,
        }
    )
    model = load_model(model_file)
    profiles = wheel_profiles(cfg, tuple(model.wheel_ids))
    r0 = float(model.parameters["wheelset.radius_m"])
    offsets = dict.fromkeys({int(w[:-1]) for w in model.wheel_ids}, 0.0)
    run = simulate_channels(cfg, model, rolling_profiles(profiles, offsets, r0), False)
    data = acquisition_chain(run.data, cfg, np.random.default_rng([cfg.seed, 1]))
    return run.channels, data.astype(np.float64), cfg


def polygon_band_columns(bands: Any, scn: Scenario, speed_mps: float, radius_m: float) -> list[int]:
    """Columns of the dominant order's band and of the one-third octave band holding it."""
    f = scn.polygon_order * speed_mps / (2.0 * math.pi * radius_m)
    cols = []
    for i, (kind, n) in enumerate(zip(bands.kind, bands.number, strict=True)):
        in_third = kind == "third_octave" and bands.lower_hz[i] <= f < bands.upper_hz[i]
        if (kind == "order" and int(n) == scn.polygon_order) or in_third:
            cols.append(i)
    return cols


@dataclass(frozen=True)
class Evaluation:
    """One scenario's comparison against the reference (bench/bench_compare.py prints them).

    ``*_z`` values are the track-class z, ``*_rel_z`` the cross-channel z. ``*_flagged_old``
    is D41's rule (``above_track_class``: z > k_sigma), ``*_new`` the D46 rule the library
    decides with (``above``). Healthy: any band of a healthy axle box flagged (a false flag);
    polygon: every polygon channel flagged in at least one of the polygon's order bands.
    """

    scenario: Scenario
    healthy_max_z: float
    healthy_max_band: str
    healthy_max_rel_z: float
    polygon_orders_min_best_z: float
    polygon_orders_min_best_rel_z: float
    polygon_dominant_min_z: float
    polygon_dominant_min_abs_excess_db: float
    polygon_third_octave_min_z: float
    k_sigma: float
    healthy_flagged_old: bool = False
    healthy_flagged_new: bool = False
    polygon_detected_old: bool = False
    polygon_detected_new: bool = False
    rules: tuple[str, ...] = ()
    generate_s: float = 0.0
    reference_s: float = 0.0

    @property
    def passed(self) -> bool:
        """Healthy channels inside the spread, the polygon's channels above it."""
        return self.healthy_max_z <= self.k_sigma < self.polygon_orders_min_best_z


def _finite(z: np.ndarray) -> np.ndarray:
    """The z values with NaN as -inf."""
    return np.where(np.isfinite(z), z, -np.inf)


def evaluate(
    seed: int, folder: Path, cache: Any, model: Any, *, timings: bool = False
) -> Evaluation:
    """Generate the scenario of ``seed`` and compare every axle-box channel with the reference.

    Healthy channels: the axle boxes of the axles without a polygon wheel (every band). Polygon
    channels: the axle boxes of the polygon wheels, in the polygon's order bands (orders
    dominant +- 3: the largest z of those bands, smallest over the polygon channels: the
    pass criterion), in the dominant order's band alone, and (reported only) in the one-third
    octave band holding the dominant order's frequency.
    """
    import time

    from polywear_ros.programs.monitoring.reference import (
        compare_channels_with_reference,
    )

    scn = draw(seed)
    t0 = time.perf_counter()
    channels, data, cfg = generate(scn, folder)
    t1 = time.perf_counter()
    v = scn.speed_kmh / 3.6
    ref = cache.get(v, cfg.sample_rate_hz)
    t2 = time.perf_counter()
    r0 = float(model.parameters["wheelset.radius_m"])
    poly = {channel_of(w) for w in scn.polygon_wheels}
    poly_axles = {w[:-1] for w in scn.polygon_wheels}
    h_best, h_band, h_abs = -math.inf, "", -math.inf
    p_best, p_best_abs, p_dom, p_dom_x, p_third = (math.inf,) * 5
    h_old = h_new = False
    p_old = p_new = True
    rules: set[str] = set()
    for c in compare_channels_with_reference(
        data, channels, cfg.sample_rate_hz, v, ref, radius_m=r0
    ):
        ch = c.channel
        if not ch.startswith("axle"):
            continue
        both = _finite(c.z)
        rel = _finite(c.z_relative)
        rules.add(c.rule)
        if ch in poly:
            own = [
                j
                for j in range(c.bands.size)
                if c.bands.kind[j] == "order"
                and abs(int(c.bands.number[j]) - scn.polygon_order) <= 3
            ]
            p_best = min(p_best, float(np.max(both[own])))
            p_old = p_old and bool(np.any(c.above_track_class[own]))
            p_new = p_new and bool(np.any(c.above[own]))
            p_best_abs = min(p_best_abs, float(np.max(rel[own])))
            for j in polygon_band_columns(c.bands, scn, v, r0):
                if c.bands.kind[j] == "order":
                    p_dom = min(p_dom, float(both[j]))
                    p_dom_x = min(p_dom_x, float(c.excess_db[j]))
                else:
                    p_third = min(p_third, float(both[j]))
        elif ch[4:].split("_")[0] not in poly_axles:
            j = int(np.argmax(both))
            h_abs = max(h_abs, float(np.max(rel)))
            h_old = h_old or bool(np.any(c.above_track_class))
            h_new = h_new or bool(np.any(c.above))
            if float(both[j]) > h_best:
                h_best, h_band = float(both[j]), f"{ch[:5]} {c.bands.label[j]}"
    return Evaluation(
        scn,
        h_best,
        h_band,
        h_abs,
        p_best,
        p_best_abs,
        p_dom,
        p_dom_x,
        p_third,
        ref.k_sigma,
        h_old,
        h_new,
        p_old,
        p_new,
        tuple(sorted(rules)),
        t1 - t0 if timings else 0.0,
        t2 - t1 if timings else 0.0,
    )
