"""Synthetic axle-box acceleration bags for the monitor tests (analytic FRF applied to known OOR).

Wheels 2L and 2R carry a 19th-order polygon (orders 15 to 22, order 19 dominant) of 0.25 mm
run-out; the six other wheels are healthy (small OOR of scattered orders, 0.03 mm run-out). The
acceleration of every wheel is ``sum_O |H_O| A_O sin(O phi + p_O + arg H_O)`` with phi the rolling
angle and H the analytic SDOF FRF of
:class:`polywear_ros.programs.monitoring.frf.AnalyticSdofFrf`
(f0 = 80 Hz, zeta = 0.2), plus white noise.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from polywear_ros.physics.oor.profile import GRID_SIZE
from polywear_ros.programs.monitoring.frf import AnalyticSdofFrf

SPEED_MPS = 70.0 / 3.6
RADIUS_M = 0.625
RATE_HZ = 2000.0
BLOCK_S = 0.1
F0_HZ = 80.0
ZETA = 0.2
WHEELS = tuple(f"{a}{s}" for a in range(1, 5) for s in "LR")
CHANNELS = tuple(f"axle{w[0]}_{'left' if w[1] == 'L' else 'right'}_z" for w in WHEELS)
POLYGON_WHEELS = ("2L", "2R")
POLYGON_RUNOUT_M = 0.25e-3
HEALTHY_RUNOUT_M = 0.03e-3
TOPIC = "/polywear/axlebox/measured"
START_NS = 1_700_000_000 * 1_000_000_000


def _theta() -> np.ndarray:
    return 2.0 * np.pi * (np.arange(GRID_SIZE) + 0.5) / GRID_SIZE


def wheel_oor(wheel: str, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orders, amplitudes (m) and phases of a wheel's OOR, scaled to its run-out."""
    rng = np.random.default_rng(seed + WHEELS.index(wheel))
    if wheel in POLYGON_WHEELS:
        orders = np.arange(15, 23)
        amps = np.exp(-(((orders - 19) / 1.3) ** 2))
        target = POLYGON_RUNOUT_M
    else:
        orders = np.array([3, 7, 11, 26])
        amps = rng.uniform(0.5, 1.0, orders.size)
        target = HEALTHY_RUNOUT_M
    phases = rng.uniform(0.0, 2.0 * np.pi, orders.size)
    th = _theta()
    prof = (amps[:, None] * np.sin(orders[:, None] * th[None, :] + phases[:, None])).sum(axis=0)
    amps = amps * target / float(prof.max() - prof.min())
    return orders, amps, phases


def acceleration(duration_s: float, seed: int = 0, noise_mps2: float = 2.0) -> np.ndarray:
    """Samples of every channel, shape (8, n)."""
    n = round(duration_s * RATE_HZ)
    t = np.arange(n) / RATE_HZ
    phi = SPEED_MPS * t / RADIUS_M
    frf = AnalyticSdofFrf(RADIUS_M, F0_HZ, ZETA)
    rng = np.random.default_rng(1000 + seed)
    out = np.empty((len(WHEELS), n))
    for i, wheel in enumerate(WHEELS):
        orders, amps, phases = wheel_oor(wheel, seed)
        h = frf(orders.astype(np.float64), SPEED_MPS)
        sig = (
            np.abs(h)[:, None]
            * amps[:, None]
            * np.sin(orders[:, None] * phi[None, :] + (phases + np.angle(h))[:, None])
        )
        out[i] = sig.sum(axis=0) + noise_mps2 * rng.standard_normal(n)
    return out


def write_bag(path: Path, duration_s: float = 10.0, seed: int = 0) -> Path:
    """A bag of AxleBoxAcceleration blocks on /polywear/axlebox/measured."""
    from polywear_ros.io.bags import open_writer
    from polywear_ros.io.typestore import AXLEBOX_TYPE, make_axlebox_block, serialize

    data = acceleration(duration_s, seed)
    per = round(BLOCK_S * RATE_HZ)
    with open_writer(path) as bag:
        bag.add_topic(TOPIC, AXLEBOX_TYPE)
        for k in range(data.shape[1] // per):
            stamp = START_NS + round(k * BLOCK_S * 1e9)
            msg = make_axlebox_block(
                CHANNELS,
                data[:, k * per : (k + 1) * per],
                RATE_HZ,
                stamp,
                speed_mps=SPEED_MPS,
                distance_m=k * BLOCK_S * SPEED_MPS,
                frame_id="axlebox",
            )
            bag.write(TOPIC, stamp, serialize(msg))
    return path


def monitor_config(path: Path, **extra: object) -> Path:
    """A monitor parameter file with the analytic FRF (the synthetic bags' own)."""
    lines = [
        "monitor:",
        "  ros__parameters:",
        "    frf_kind: analytic_sdof",
        f"    frf_f0_hz: {F0_HZ}",
        f"    frf_zeta: {ZETA}",
    ]
    # the synthetic bags are not the locomotive's: compare with the simulated topic, not with
    # the model's track-class reference (docs/decisions.md D41)
    extra = {"comparison_reference": "simulated_topic", **extra}
    for k, v in extra.items():
        text = (
            ("true" if v else "false")
            if isinstance(v, bool)
            else (f'"{v}"' if isinstance(v, str) else repr(v))
        )
        lines.append(f"    {k}: {text}")
    path.write_text("\n".join(lines) + "\n")
    return path


def expected_dominant_level_db(wheel: str) -> float:
    """Level of the dominant order (dB re 1 um) of a wheel's synthetic OOR."""
    _, amps, _ = wheel_oor(wheel)
    return 20.0 * math.log10(float(amps.max()) / 1e-6)
