"""Sensor faults (issue 11 item 4): the detectors and the pipeline on model-generated data.

No inverse crime: the data come from the demo bag's generator (locomotive model of
config/locomotive.yaml, random vertical FRA 5 track, 0.05 m/s^2 sensor noise, 2 kHz anti-alias
low-pass, 5 kHz, float32), the faults are injected by test/fault_inject.py (what the fault does to
a signal, not what the detector looks for), and the thresholds of
polywear_ros/programs/monitoring/faults.py were chosen on records of other seeds and speeds
(seeds 53, 11, 7, 41, 61, 29 at 30-120 km/h, docs/decisions.md D24); the records here are seeds
101, 103, 107 and 109 at 40, 85, 110 and 80 km/h, with other polygons.

The first 0.2 s of every record are cut: the simulation starts from its static equilibrium and
its first milliseconds carry a start transient (second differences up to 130 robust standard
deviations) that no sensor records.

Run with ``-s`` to see the false-alarm count and the statistics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import fault_inject as fi
import numpy as np
import numpy.typing as npt
import pytest
from conftest import ROOT

from polywear_ros.programs.monitoring.alerts import Alert, AlertLevel, AlertTracker
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.faults import (
    ACTION_LEFT_OUT,
    ACTION_REPAIRED,
    ACTION_UNTRUSTED,
    FaultReport,
    FaultThresholds,
    SensorFaultDetector,
    channel_diagnostic_name,
    channel_status,
)
from polywear_ros.programs.monitoring.frf import FrfProvider, build_frf_provider
from polywear_ros.programs.monitoring.limits import LimitCheck
from polywear_ros.programs.monitoring.pipeline import BlockResult, MonitorPipeline, WheelUpdate
from polywear_ros.programs.studies.demo_data import (
    DemoBagConfig,
    acquisition_chain,
    simulate_channels,
    wheel_profiles,
)

FloatArray = npt.NDArray[np.float64]

MODEL = ROOT / "config" / "locomotive.yaml"
FS = 5000.0
PER = 500  # 0.1 s blocks, as the demo bag's
CUT = 1000  # the first 0.2 s: the simulation's start transient
WHEELS = ("1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R")


@dataclass(frozen=True)
class Record:
    """Generated axle-box channels (the 8 boxes), float32 values as in a bag, m/s^2."""

    cfg: DemoBagConfig
    channels: tuple[str, ...]
    data: FloatArray
    polygon: tuple[str, ...]


def _generate(model: Any, **kw: Any) -> Record:
    cfg = replace(DemoBagConfig(), model_config=str(MODEL), **kw)
    profiles = wheel_profiles(cfg, tuple(model.wheel_ids))
    run = simulate_channels(cfg, model, profiles, progress=False)
    assert not run.contact_lost
    channels = run.channels
    data = acquisition_chain(run.data, cfg, np.random.default_rng([cfg.seed, 1]))
    return Record(cfg, channels[:8], data[:8, CUT:].astype(np.float64), tuple(cfg.polygon_wheels))


@pytest.fixture(scope="module")
def model() -> Any:
    from polywear_ros.physics.dynamics import load_model

    return load_model(MODEL)


@pytest.fixture(scope="module")
def clean(model: Any) -> list[Record]:
    """Clean records for the detectors: an in-band polygon at 40 km/h, none, a high speed."""
    return [
        _generate(
            model,
            duration_s=5.2,
            speed_kmh=40.0,
            seed=101,
            track_seed=6,
            polygon_wheels=("1L", "1R"),
            polygon_dominant_order=10,
            polygon_orders=(7.0, 13.0),
            polygon_runout_m=1.5e-4,
        ),
        _generate(model, duration_s=5.2, speed_kmh=85.0, seed=103, track_seed=7, polygon_wheels=()),
        _generate(
            model,
            duration_s=5.2,
            speed_kmh=110.0,
            seed=107,
            track_seed=8,
            polygon_wheels=("4R",),
            polygon_dominant_order=18,
            polygon_orders=(15.0, 21.0),
            polygon_runout_m=2.0e-4,
        ),
    ]


def _check_all(
    rec: Record, data: FloatArray, th: FaultThresholds | None = None
) -> list[tuple[FaultReport, ...]]:
    det = SensorFaultDetector(th)
    return [
        det.check(rec.channels, WHEELS, data[:, k * PER : (k + 1) * PER], FS).reports
        for k in range(data.shape[1] // PER)
    ]


def _kinds(reports: list[tuple[FaultReport, ...]]) -> dict[tuple[str, str], list[int]]:
    """(channel, kind) -> the blocks that reported it."""
    out: dict[tuple[str, str], list[int]] = {}
    for k, block in enumerate(reports):
        for r in block:
            out.setdefault((r.channel, r.kind), []).append(k)
    return out


# -- the detectors ------------------------------------------------------------------------------


def test_no_false_fault_on_clean_data(clean: list[Record]) -> None:
    blocks = 0
    found: list[FaultReport] = []
    for rec in clean:
        reports = _check_all(rec, rec.data)
        blocks += len(reports) * len(rec.channels)
        found += [r for b in reports for r in b]
    print(f"\nclean channel blocks {blocks}, false faults {len(found)}")
    assert blocks >= 1000
    assert found == []


def test_clipping_at_a_sensor_range(clean: list[Record]) -> None:
    for rec in clean:
        row = 2
        level = float(np.percentile(np.abs(rec.data[row]), 99.0))  # clips ~1 % of the samples
        data = fi.clip(rec.data, row, level)
        changed = np.sum(data != rec.data, axis=1)
        assert changed[row] > 0
        assert changed.sum() == changed[row]
        reports = _check_all(rec, data)
        got = _kinds(reports)
        assert set(got) <= {(rec.channels[row], "clipping")}
        per_block = (data[row] != rec.data[row])[: len(reports) * PER].reshape(-1, PER).sum(axis=1)
        expected = set(np.flatnonzero(per_block >= FaultThresholds().clip_min_samples).tolist())
        assert expected, "the clip level touched no block"
        assert expected <= set(got[(rec.channels[row], "clipping")])
        # a configured range finds the clipped samples too, one at a time
        ranged = _check_all(rec, data, FaultThresholds(sensor_range_mps2=level))
        assert set(np.flatnonzero(per_block > 0).tolist()) <= set(
            _kinds(ranged)[(rec.channels[row], "clipping")]
        )


def test_dropout_zeros_and_missing_stretch(clean: list[Record]) -> None:
    rec = clean[0]
    reports = _check_all(rec, fi.zero(rec.data, 3, 10 * PER, 12 * PER))
    assert _kinds(reports) == {(rec.channels[3], "dropout"): [10, 11]}
    assert all(r.action.startswith(ACTION_LEFT_OUT) for b in reports for r in b)
    # 20 samples (4 ms) held at the last value, inside block 20
    reports = _check_all(rec, fi.hold(rec.data, 5, 20 * PER + 123, 20 * PER + 143))
    assert _kinds(reports) == {(rec.channels[5], "dropout"): [20]}
    # a stretch of zeros inside a block
    reports = _check_all(rec, fi.zero(rec.data, 0, 30 * PER + 200, 30 * PER + 260))
    assert _kinds(reports) == {(rec.channels[0], "dropout"): [30]}


def test_spikes_repaired_when_few_left_out_when_many(clean: list[Record]) -> None:
    for rec in clean:
        row, k = 4, 15
        pos = k * PER + np.array([57, 211, 390])
        amp = 10.0 * float(np.std(rec.data[row]))
        data = fi.add_spikes(rec.data, row, pos, amp)
        det = SensorFaultDetector()
        for j in range(k):
            det.check(rec.channels, WHEELS, data[:, j * PER : (j + 1) * PER], FS)
        h = det.check(rec.channels, WHEELS, data[:, k * PER : (k + 1) * PER], FS)
        assert [(r.channel, r.kind) for r in h.reports] == [(rec.channels[row], "spikes")]
        assert h.reports[0].action.startswith(ACTION_REPAIRED)
        assert h.usable[row]
        assert h.trusted[row]
        clean_block = rec.data[row, k * PER : (k + 1) * PER]
        err = float(np.max(np.abs(h.data[row] - clean_block)))
        assert err < 0.1 * amp, err  # the spike is gone, the interpolation is close
        # 12 spikes in one block: more than can be repaired
        many = fi.add_spikes(rec.data, row, k * PER + np.arange(20, 480, 40), amp)
        got = _check_all(rec, many)
        assert _kinds(got) == {(rec.channels[row], "spikes"): [k]}
        assert got[k][0].action.startswith(ACTION_LEFT_OUT)


def test_frozen_channel(clean: list[Record]) -> None:
    rec = clean[1]
    reports = _check_all(rec, fi.freeze(rec.data, 6, 8 * PER, 20 * PER))
    assert _kinds(reports) == {(rec.channels[6], "frozen"): list(range(8, 20))}


def test_dead_channel_noise_only(clean: list[Record]) -> None:
    rng = np.random.default_rng(3)
    for rec in clean:
        # electrical noise at the sensor-noise level of the generator
        data = fi.replace_by_noise(rec.data, 1, 0.05, rng)
        got = _kinds(_check_all(rec, data))
        assert set(got) == {(rec.channels[1], "dead")}
        assert len(got[(rec.channels[1], "dead")]) == rec.data.shape[1] // PER
        # four times that: dead where the vibration is far above it, else a (very) low gain;
        # never used either way
        det = SensorFaultDetector()
        loud = fi.replace_by_noise(rec.data, 1, 0.2, rng)
        for k in range(loud.shape[1] // PER):
            h = det.check(rec.channels, WHEELS, loud[:, k * PER : (k + 1) * PER], FS)
            assert {r.channel for r in h.reports} <= {rec.channels[1]}
            if k >= FaultThresholds().warmup_blocks:
                assert not (h.usable[1] and h.trusted[1]), k


@pytest.mark.parametrize("gain", [0.3, 3.0])
def test_wrong_gain(clean: list[Record], gain: float) -> None:
    warm = FaultThresholds().warmup_blocks
    for rec in clean:
        for row in (0, 7):
            reports = _check_all(rec, fi.scale_gain(rec.data, row, gain))
            got = _kinds(reports)
            assert set(got) == {(rec.channels[row], "gain")}, got.keys()
            assert got[(rec.channels[row], "gain")] == list(range(warm - 1, len(reports)))
            assert reports[-1][0].action.startswith(ACTION_UNTRUSTED)


def test_wrong_gain_recovers(clean: list[Record]) -> None:
    rec = clean[1]
    reports = _check_all(rec, fi.scale_gain(rec.data, 2, 3.0, 0, 20 * PER))
    blocks = _kinds(reports)[(rec.channels[2], "gain")]
    assert blocks[0] == FaultThresholds().warmup_blocks - 1
    assert 20 <= blocks[-1] < 35  # the EWMA forgets within about 10 blocks


def test_wrong_polarity_names_the_flipped_channel(clean: list[Record]) -> None:
    for rec in clean:
        for row in range(8):
            reports = _check_all(rec, fi.flip_polarity(rec.data, row))
            got = _kinds(reports)
            assert {k for _, k in got} == {"polarity"}
            partner = row + 1 if row % 2 == 0 else row - 1
            # the vote needs 1.5 s of history: until then both channels of the axle are untrusted
            assert {c for c, _ in got} <= {rec.channels[row], rec.channels[partner]}
            assert [r.channel for r in reports[-1]] == [rec.channels[row]], (rec.cfg.seed, row)
            assert got[(rec.channels[row], "polarity")][-1] == len(reports) - 1


def test_channel_status_text() -> None:
    reps = (
        FaultReport("a", "spikes", "2 spike(s)", "repaired: x", 1),
        FaultReport("b", "dead", "ratio 0.01", "left out: y", 2),
    )
    assert channel_status("c", reps) == (0, "OK: no sensor fault", {})
    level, msg, values = channel_status("b", reps)
    assert level == 2
    assert msg.startswith("ERROR: dead")
    assert values["dead"] == "ratio 0.01"
    assert channel_diagnostic_name("axle1_left_z") == "polywear/channel/axle1_left_z"


def test_tracker_mark_stale_now() -> None:
    tr = AlertTracker(stale_timeout_s=60.0)
    check = LimitCheck(0, "run-out 0.05 mm", 2e-4, 0.5e-4, 0.25, 0.8)
    tr.update("1L", check, 1.0)
    a = tr.mark_stale("1L", 2.0, "channel x frozen")
    assert a is not None
    assert a.level == AlertLevel.STALE
    assert a.reason.startswith("channel x")
    assert tr.mark_stale("1L", 3.0, "again") is None
    assert tr.update("1L", check, 4.0).level == AlertLevel.OK


# -- the pipeline ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def provider() -> FrfProvider:
    return build_frf_provider(MonitorConfig(), ROOT)


@pytest.fixture(scope="module")
def stream(model: Any) -> Record:
    """The bag-like stream: 80 km/h, a 0.25 mm order-19 polygon on 2L/2R (ERROR)."""
    return _generate(
        model,
        duration_s=7.6,
        speed_kmh=80.0,
        seed=109,
        track_seed=10,
        polygon_wheels=("2L", "2R"),
        polygon_dominant_order=19,
        polygon_orders=(15.0, 22.0),
        polygon_runout_m=2.5e-4,
    )


@dataclass
class Run:
    """What a pipeline run gave."""

    pipe: MonitorPipeline
    results: list[BlockResult]

    @property
    def alerts(self) -> list[Alert]:
        return [u.alert for r in self.results for u in r.updates] + [
            a for r in self.results for a in r.stale
        ]

    @property
    def faults(self) -> list[FaultReport]:
        return [f for r in self.results for f in r.faults]


def _run(rec: Record, provider: FrfProvider, data: FloatArray, drop: str | None = None) -> Run:
    pipe = MonitorPipeline(MonitorConfig(), frf_provider=provider)
    keep = [i for i, c in enumerate(rec.channels) if c != drop]
    names = [rec.channels[i] for i in keep]
    v = rec.cfg.speed_mps
    out = []
    for k in range(data.shape[1] // PER):
        t = k * PER / FS
        block = data[keep, k * PER : (k + 1) * PER].astype(np.float32)
        out.append(pipe.process_block(names, block, FS, t, v, v * t))
    return Run(pipe, out)


@pytest.fixture(scope="module")
def reference(stream: Record, provider: FrfProvider) -> Run:
    return _run(stream, provider, stream.data)


def _same_estimate(a: WheelUpdate, b: WheelUpdate) -> bool:
    """The same estimate to its own precision.

    Not bit for bit: each axle's rotation is found in the vibration, the vehicle's wheels share
    one angle (the mean of the axles') when their sizes agree, and the speed signal is
    calibrated on all axle boxes, so a fault on one channel moves the others' angle by parts
    in 1e6 (and the run-out in the last digits).
    """
    ea, eb = a.estimate, b.estimate
    assert ea is not None
    assert eb is not None
    ca, cb = np.asarray(ea.order_coefficients_m), np.asarray(eb.order_coefficients_m)
    scale = max(float(np.max(np.abs(cb))), 1e-9)
    return (
        a.time_s == b.time_s
        and a.alert.level == b.alert.level
        and a.dominant_order == b.dominant_order
        and abs(ea.runout_m - eb.runout_m) <= 1e-3 * max(eb.runout_m, 1e-7)
        and np.array_equal(ea.resolved, eb.resolved)
        # every order's coefficient within 1e-3 of the largest (a noise order's level in dB
        # moves more for the same change)
        and float(np.max(np.abs(ca - cb))) <= 1e-3 * scale
    )


def _wheel(channel: str) -> str:
    return dict(
        zip(
            [f"axle{w[0]}_{'left' if w[1] == 'L' else 'right'}_z" for w in WHEELS],
            WHEELS,
            strict=True,
        )
    )[channel]


def _no_false_alert(run: Run, rec: Record) -> None:
    for a in run.alerts:
        if a.wheel_id in rec.polygon:
            assert a.level in (AlertLevel.ERROR, AlertLevel.STALE), a
        else:
            assert a.level in (AlertLevel.OK, AlertLevel.STALE), a


def test_reference_run_is_clean(reference: Run, stream: Record) -> None:
    assert reference.faults == []
    levels = {w: a.level for w, a in reference.pipe.states().items()}
    assert levels == {w: (2 if w in stream.polygon else 0) for w in WHEELS}, levels


B0, B1 = 8, 18  # the transient faults: blocks 8-17 (0.8-1.8 s), before the last windows

TRANSIENT: dict[str, tuple[str, Callable[[FloatArray], FloatArray]]] = {
    "clipping": (
        "axle3_left_z",
        lambda d: fi.clip(d, 4, 0.5 * float(np.max(np.abs(d[4]))), B0 * PER, B1 * PER),
    ),
    "dropout": ("axle2_left_z", lambda d: fi.zero(d, 2, B0 * PER, B1 * PER)),
    "spikes": (
        "axle1_right_z",
        lambda d: fi.add_spikes(d, 1, np.arange(B0 * PER + 37, B1 * PER, 170), 40.0),
    ),
}


@pytest.mark.parametrize("kind", sorted(TRANSIENT))
def test_transient_fault_through_the_pipeline(
    kind: str, stream: Record, provider: FrfProvider, reference: Run
) -> None:
    channel, inject = TRANSIENT[kind]
    run = _run(stream, provider, inject(stream.data))
    kinds = {(f.channel, f.kind) for f in run.faults}
    assert kinds == {(channel, kind)}, kinds
    _no_false_alert(run, stream)
    # the last estimates come from windows after the fault: the other wheels' are the clean
    # ones, to the estimate's precision (_same_estimate; the faulty channel's window
    # restarted, so its hops moved)
    for w in WHEELS:
        if w != _wheel(channel):
            assert _same_estimate(run.pipe.latest[w], reference.pipe.latest[w]), w
    assert {w: a.level for w, a in run.pipe.states().items()} == {
        w: a.level for w, a in reference.pipe.states().items()
    }


def _dead(d: FloatArray, row: int, start: int = 0) -> FloatArray:
    return fi.replace_by_noise(d, row, 0.05, np.random.default_rng(11), start)


WHOLE: dict[str, tuple[int, Callable[[FloatArray], FloatArray]]] = {
    "frozen": (5, lambda d: fi.freeze(d, 5)),
    "dead": (6, lambda d: _dead(d, 6)),
    "gain": (0, lambda d: fi.scale_gain(d, 0, 0.3)),
    "gain3": (7, lambda d: fi.scale_gain(d, 7, 3.0)),
    "polarity": (3, lambda d: fi.flip_polarity(d, 3)),
}


@pytest.mark.parametrize("name", sorted(WHOLE))
def test_faulty_channel_through_the_pipeline(
    name: str, stream: Record, provider: FrfProvider, reference: Run
) -> None:
    row, inject = WHOLE[name]
    channel = stream.channels[row]
    wheel = _wheel(channel)
    run = _run(stream, provider, inject(stream.data))
    kinds = {f.kind for f in run.faults if f.channel == channel}
    assert kinds == {name.rstrip("3")}, kinds
    assert {f.channel for f in run.faults} <= {channel, stream.channels[row ^ 1]}
    _no_false_alert(run, stream)
    assert not any(u.wheel_id == wheel for r in run.results[15:] for u in r.updates)
    # the other wheels: as if the channel were not there, to the estimate's precision (a
    # polarity fault's axle partner is untrusted too until the vote, so its hops moved: its
    # level is checked below)
    without = _run(stream, provider, stream.data, drop=channel)
    partner = _wheel(stream.channels[row ^ 1])
    for w in WHEELS:
        if w != wheel and not (name == "polarity" and w == partner):
            assert _same_estimate(run.pipe.latest[w], without.pipe.latest[w]), w
    # ... and their alerts those of the clean run
    states = run.pipe.states()
    for w in WHEELS:
        if w != wheel:
            assert states[w].level == reference.pipe.states()[w].level, w
    if name in ("frozen", "dead"):
        assert states[wheel].level == AlertLevel.STALE
        assert channel in states[wheel].reason
        assert name in states[wheel].reason
        assert [a.wheel_id for r in run.results for a in r.stale] == [wheel]
    else:
        assert wheel not in states  # never trusted: unknown


@pytest.mark.parametrize("fault", ["dead", "gain", "frozen"])
def test_polygonal_wheel_keeps_its_alert(
    fault: str, stream: Record, provider: FrfProvider, reference: Run
) -> None:
    """A fault on 2L after its ERROR (at 3.2 s): ERROR kept or STALE, never OK/WARN."""
    start = 40 * PER
    inject = {
        "dead": lambda d: _dead(d, 2, start),
        "gain": lambda d: fi.scale_gain(d, 2, 0.3, start),
        "frozen": lambda d: fi.freeze(d, 2, start),
    }[fault]
    run = _run(stream, provider, inject(stream.data))
    first = [a for a in run.alerts if a.wheel_id == "2L"]
    assert first
    assert first[0].level == AlertLevel.ERROR
    assert first[0].time_s < start / FS
    _no_false_alert(run, stream)
    expected = AlertLevel.ERROR if fault == "gain" else AlertLevel.STALE
    assert run.pipe.states()["2L"].level == expected
    assert run.pipe.states()["2R"].level == AlertLevel.ERROR


def test_detection_can_be_switched_off(stream: Record, provider: FrfProvider) -> None:
    pipe = MonitorPipeline(MonitorConfig(fault_detection=False), frf_provider=provider)
    data = fi.zero(stream.data, 0, 0, 2 * PER).astype(np.float32)
    res = pipe.process_block(stream.channels, data[:, :PER], FS, 0.0, stream.cfg.speed_mps)
    assert res.faults == ()
    assert pipe.faults is None
