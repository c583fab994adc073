"""A synthetic fleet for the condition-store tests and benchmarks (issue 13).

Every run of every vehicle is a short bag of AxleBoxAcceleration blocks made as in
``monitor_synth`` (the analytic SDOF FRF applied to a known OOR, white noise 2 m/s^2, plus a
track excitation common to all axle boxes, 10-60 Hz at 3 m/s^2 RMS), 70 km/h,
with the vehicle's odometer at the bag's start in its metadata (``custom_data``
``polywear.odometer_start_km``). Runs are ``RUN_KM`` apart.

Wheels (documented rates): 2L and 2R of every vehicle carry an order-19 polygon (orders 15-22)
whose run-out grows with the km since its last re-profiling x as a power law
``r(x) = R0 (1 + x / X0)^p``, concave in dB like the seed's tracking test (Table 5-1: +6.96 dB in
the first 27,400 km, +3.78 dB in the next 22,400 km) and NOT the forecast's exponential model
(no inverse crime). ``p`` is set by the km at which the wheel reaches the 0.2 mm limit,
:func:`crossing_km` (between 20,000 and 46,200 km, per vehicle). The six other wheels are
healthy (0.03 mm, constant). Re-profilings: wheel 2L of vehicle 3 (recorded with ``polywear
reprofile``) and of vehicle 7 (not recorded: to be detected) is re-profiled before run
``REPROFILE_RUN``, after which it starts again from R0. Sensor faults (``fault_inject``):
vehicle 5's 1L channel frozen in runs 4-6 (its wheel has no estimate there), vehicle 9's 2R
channel with 30 m/s^2 spikes in runs 3 and 8 (repaired by the pipeline).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import fault_inject
import monitor_synth as ms
import numpy as np
import scipy.signal as sps
import yaml

from polywear_ros.programs.monitoring.frf import AnalyticSdofFrf

R0_M = 0.06e-3
X0_KM = 10_000.0
LIMIT_M = 0.2e-3
RUN_KM = 2_500.0
REPROFILE_RUN = 10
REPROFILED_RECORDED = 3
REPROFILED_DETECTED = 7
FROZEN_VEHICLE = 5
SPIKY_VEHICLE = 9
_CROSSING_2L_KM = (22_000, 26_000, 30_000, 34_000, 38_000, 42_000, 24_000, 28_000, 32_000, 36_000)
DAY_NS = 86_400 * 1_000_000_000


@dataclass(frozen=True)
class FleetSpec:
    """The fleet: which vehicles (0-based indices), runs per vehicle, the bags' length in s."""

    vehicles: tuple[int, ...] = tuple(range(10))
    runs: int = 20
    bag_s: float = 4.0
    axles: int = 4


#: The make-test fleet: every vehicle and run, the axle boxes of axles 1 and 2 only (the
#: growing wheels, the frozen channel; half the analysis).
REDUCED = FleetSpec(axles=2)


def vehicle_id(v: int) -> str:
    """The id of vehicle v (0-based): ``V01``..."""
    return f"V{v + 1:02d}"


def odometer_start_km(v: int) -> float:
    """Vehicle v's odometer at its first run, km."""
    return 100_000.0 + 7_300.0 * v


def crossing_km(v: int, wheel: str) -> float:
    """Km since re-profiling at which a growing wheel reaches the limit."""
    base = _CROSSING_2L_KM[v % len(_CROSSING_2L_KM)]
    return base * (1.1 if wheel == "2R" else 1.0)


def exponent(v: int, wheel: str) -> float:
    """The power-law exponent p of a growing wheel."""
    return math.log(LIMIT_M / R0_M) / math.log1p(crossing_km(v, wheel) / X0_KM)


def reprofile_km(v: int, wheel: str) -> float | None:
    """Odometer of the wheel's re-profiling in the fleet's span (None: not re-profiled)."""
    if wheel == "2L" and v + 1 in (REPROFILED_RECORDED, REPROFILED_DETECTED):
        return odometer_start_km(v) + (REPROFILE_RUN - 0.5) * RUN_KM
    return None


def true_runout_m(v: int, wheel: str, odometer_km: float) -> float:
    """The wheel's true run-out at an odometer, m (module docstring)."""
    if wheel not in ms.POLYGON_WHEELS:
        return ms.HEALTHY_RUNOUT_M
    since = odometer_start_km(v)  # the first profile is new at the first run
    rp = reprofile_km(v, wheel)
    x = odometer_km - since if rp is None or odometer_km < rp else odometer_km - rp
    return R0_M * (1.0 + max(x, 0.0) / X0_KM) ** exponent(v, wheel)


def true_limit_odometer_km(v: int, wheel: str) -> float:
    """Odometer at which the growing wheel reaches the limit (the first profile)."""
    return odometer_start_km(v) + crossing_km(v, wheel)


def _acceleration(
    v: int, run: int, odometer_km: float, duration_s: float, axles: int
) -> np.ndarray:
    n = round(duration_s * ms.RATE_HZ)
    t = np.arange(n) / ms.RATE_HZ
    phi = ms.SPEED_MPS * t / ms.RADIUS_M
    frf = AnalyticSdofFrf(ms.RADIUS_M, ms.F0_HZ, ms.ZETA)
    rng = np.random.default_rng(10_000 * v + run)
    # the track's vertical excitation, common to every axle box (10-60 Hz, 3 m/s^2 RMS): what
    # makes left and right agree in sign on a real vehicle (the polarity check reads it)
    sos = sps.butter(4, (10.0, 60.0), btype="band", output="sos", fs=ms.RATE_HZ)
    track = sps.sosfilt(sos, rng.standard_normal(n))
    track *= 3.0 / float(np.sqrt(np.mean(track**2)))
    wheels = ms.WHEELS[: 2 * axles]
    out = np.empty((len(wheels), n))
    for i, wheel in enumerate(wheels):
        orders, amps, phases = ms.wheel_oor(wheel, seed=v)
        amps = amps * (true_runout_m(v, wheel, odometer_km) / _unit_runout(wheel, v))
        h = frf(orders.astype(np.float64), ms.SPEED_MPS)
        arg = orders[:, None] * phi[None, :] + (phases + np.angle(h))[:, None]
        sig = (np.abs(h)[:, None] * amps[:, None] * np.sin(arg)).sum(axis=0)
        out[i] = sig + track + 2.0 * rng.standard_normal(n)
    if v + 1 == FROZEN_VEHICLE and 4 <= run <= 6:
        out = fault_inject.freeze(out, ms.WHEELS.index("1L"), n // 10)
    if v + 1 == SPIKY_VEHICLE and run in (3, 8):
        out = fault_inject.add_spikes(out, ms.WHEELS.index("2R"), np.arange(500, n, 1500), 30.0)
    return out


def _unit_runout(wheel: str, v: int) -> float:
    return ms.POLYGON_RUNOUT_M if wheel in ms.POLYGON_WHEELS else ms.HEALTHY_RUNOUT_M


def write_run(folder: Path, v: int, run: int, spec: FleetSpec) -> Path:
    """Write run ``run`` of vehicle ``v`` as a bag under ``folder``; its path."""
    from polywear_ros.io.bags import open_writer
    from polywear_ros.io.typestore import AXLEBOX_TYPE, make_axlebox_block, serialize

    start_km = odometer_start_km(v) + run * RUN_KM
    path = folder / vehicle_id(v) / f"run{run:02d}"
    data = _acceleration(v, run, start_km, spec.bag_s, spec.axles)
    per = round(ms.BLOCK_S * ms.RATE_HZ)
    t0 = ms.START_NS + run * DAY_NS + v * 3_600_000_000_000
    with open_writer(path) as bag:
        bag.add_topic(ms.TOPIC, AXLEBOX_TYPE)
        for k in range(data.shape[1] // per):
            stamp = t0 + round(k * ms.BLOCK_S * 1e9)
            msg = make_axlebox_block(
                ms.CHANNELS[: data.shape[0]],
                data[:, k * per : (k + 1) * per],
                ms.RATE_HZ,
                stamp,
                speed_mps=ms.SPEED_MPS,
                distance_m=k * ms.BLOCK_S * ms.SPEED_MPS,
                frame_id="axlebox",
            )
            bag.write(ms.TOPIC, stamp, serialize(msg))
    set_odometer_start(path, start_km)
    return path


def set_odometer_start(bag: Path, km: float) -> None:
    """Put the odometer start into the bag's metadata custom_data."""
    meta = bag / "metadata.yaml"
    doc = yaml.safe_load(meta.read_text())
    info = doc["rosbag2_bagfile_information"]
    info["custom_data"] = {**(info.get("custom_data") or {}), "polywear.odometer_start_km": f"{km}"}
    meta.write_text(yaml.safe_dump(doc, sort_keys=False, width=2**16))


def write_fleet(folder: Path, spec: FleetSpec = FleetSpec()) -> dict[str, list[Path]]:
    """Write every run of every vehicle; vehicle id -> its bags."""
    return {
        vehicle_id(v): [write_run(folder, v, run, spec) for run in range(spec.runs)]
        for v in spec.vehicles
    }
