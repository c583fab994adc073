"""Intervals on the OOR estimates (issue 12 item 3, docs/decisions.md D44/D45).

- the noise interval against the analytic standard error of a synchronous average (a sinusoid
  in white noise of known variance, plain numpy);
- the model part: the delta-method sensitivities against inverting through each sampled
  model's FRF;
- the alert policy's truth table, through the state machine and through ``evaluate``;
- the message fields through CDR (rosbags and rclpy) and an older record without them.
"""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from conftest import ROOT
from scipy.stats import norm

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.alerts import AlertStateMachine
from polywear_ros.programs.monitoring.estimate import estimate_oor, estimate_oor_groups
from polywear_ros.programs.monitoring.limits import (
    LimitCheck,
    RunoutLimits,
    alert_level,
    evaluate,
)
from polywear_ros.programs.monitoring.uncertainty import (
    ParameterUncertainty,
    _runouts,
    model_coefficients,
    oor_interval,
)

RADIUS = 0.46
REV_HZ = 10.0
FS = 2000.0
ORDER = 12


def _sine_in_noise(
    rng: np.random.Generator, amplitude: float, sigma: float, revolutions: int
) -> tuple[np.ndarray, np.ndarray, float]:
    n = round(revolutions * FS / REV_HZ) + 5
    t = np.arange(n) / FS
    theta = 2 * np.pi * REV_HZ * t
    x = amplitude * np.sin(ORDER * theta + 0.7) + rng.normal(0.0, sigma, n)
    return t, x, 2 * np.pi * RADIUS * REV_HZ


def test_noise_power_is_the_standard_error_of_the_synchronous_average() -> None:
    """The estimate's noise floor is the analytic standard error of the average.

    White noise sigma over n samples puts 4 sigma^2 / n on a complex order coefficient (sigma /
    sqrt(N) per sample of the mean of N revolutions of M samples, and the DFT's 2 / M scaling).
    """
    rng = np.random.default_rng(12)
    sigma, revs = 0.02, 64
    t, x, v = _sine_in_noise(rng, 1e-3, sigma, revs)
    est = estimate_oor(t, x, v, RADIUS, np.ones(40, dtype=complex), 40)
    n_used = est.revolutions * FS / REV_HZ
    expected = 4.0 * sigma**2 / n_used
    noise = 1e-12 * 10.0 ** (est.noise_level_db / 10.0)
    others = [o for o in range(3, 31) if o != ORDER]
    assert np.mean(noise[np.array(others) - 1]) == pytest.approx(expected, rel=0.08)


def test_noise_interval_of_a_sinusoid_matches_the_normal_quantiles() -> None:
    """The noise interval is the normal one at high SNR.

    The amplitude's noise is then normal with sigma_a = sqrt(P / 2): the 90 % interval is
    |c| -+ 1.645 sigma_a, the run-out's (one order) twice that.
    """
    rng = np.random.default_rng(5)
    t, x, v = _sine_in_noise(rng, 5e-3, 0.02, 64)  # sigma_a 0.25e-3: SNR 26 dB
    est = estimate_oor(t, x, v, RADIUS, np.ones(40, dtype=complex), 40)
    iv = oor_interval(est, confidence=0.9, samples=4000)
    p = 1e-12 * 10.0 ** (est.noise_level_db[ORDER - 1] / 10.0)
    half = norm.ppf(0.95) * math.sqrt(p / 2.0)
    amp = abs(est.order_coefficients_m[ORDER - 1])
    assert 1e-6 * 10 ** (iv.level_upper_db[ORDER - 1] / 20) == pytest.approx(amp + half, rel=0.01)
    assert 1e-6 * 10 ** (iv.level_lower_db[ORDER - 1] / 20) == pytest.approx(amp - half, rel=0.01)
    assert est.resolved.sum() == 1
    assert iv.runout_upper_m - iv.runout_lower_m == pytest.approx(4.0 * half, rel=0.08)
    assert iv.source == "noise"


def test_noise_interval_covers_the_true_amplitude_at_its_confidence() -> None:
    """Over independent noise draws the 90 % level interval holds the truth about 90 %."""
    rng = np.random.default_rng(77)
    amplitude = 3e-3  # sigma_a 0.35e-3: SNR 19 dB
    hits = []
    for _ in range(120):
        t, x, v = _sine_in_noise(rng, amplitude, 0.02, 32)
        est = estimate_oor(t, x, v, RADIUS, np.ones(40, dtype=complex), 40)
        iv = oor_interval(est, confidence=0.9, samples=400, seed=int(rng.integers(1 << 30)))
        true_db = 20 * math.log10(amplitude / 1e-6)
        hits.append(iv.level_lower_db[ORDER - 1] <= true_db <= iv.level_upper_db[ORDER - 1])
    # binomial(120, 0.9): 0.9 +- 0.027 (1-sigma)
    assert 0.82 <= np.mean(hits) <= 0.97


def test_bad_interval_arguments_are_named() -> None:
    rng = np.random.default_rng(1)
    t, x, v = _sine_in_noise(rng, 1e-4, 0.02, 8)
    est = estimate_oor(t, x, v, RADIUS, np.ones(40, dtype=complex), 40)
    with pytest.raises(InputError, match="confidence"):
        oor_interval(est, confidence=1.5)
    with pytest.raises(InputError, match="samples"):
        oor_interval(est, samples=3)
    prior = ParameterUncertainty.prior(("track.kz_npm",), 0.3)
    with pytest.raises(InputError, match="coefficient_variants_m"):
        oor_interval(est, parameters=prior)
    with pytest.raises(InputError, match="relative_range"):
        ParameterUncertainty.prior(("track.kz_npm",), 1.2)


def test_prior_variance_is_the_log_uniform_span() -> None:
    p = ParameterUncertainty.prior(("a", "b"), 0.3)
    expected = (math.log(1.3) - math.log(0.7)) ** 2 / 12
    assert np.allclose(p.covariance, np.eye(2) * expected)
    draws = np.log(np.random.default_rng(3).uniform(0.7, 1.3, 200_000))
    assert p.steps[0] == pytest.approx(draws.std(), rel=0.05)


# --- the model part: delta method against sampling the model ----------------------------------


@pytest.fixture(scope="module")
def model_case() -> dict[str, Any]:
    """A polygon wheel's axle-box response through the locomotive's FRF, 90 km/h."""
    from polywear_ros.physics.dynamics import load_model
    from polywear_ros.programs.monitoring.channels import ChannelSpec
    from polywear_ros.programs.monitoring.frf import ModelFrf

    model = load_model(ROOT / "config" / "locomotive.yaml")
    frf = ModelFrf(model, "per_wheel", 0.5, 0.25)
    spec = ChannelSpec("axle1_left_z", "1L", 0.625)
    speed = 25.0
    rev_hz = speed / (2 * np.pi * 0.625)
    fs = 4000.0
    n = round(24 / rev_hz * fs)
    t = np.arange(n) / fs
    theta = 2 * np.pi * rev_hz * t
    h = frf.for_channel(spec)(np.arange(1, 41, dtype=float), speed)
    rng = np.random.default_rng(8)
    x = rng.normal(0.0, 0.05, n)
    for o, a in ((18, 8e-5), (19, 1.2e-4), (20, 6e-5)):
        x += np.abs(h[o - 1]) * a * np.sin(o * theta + np.angle(h[o - 1]) + 0.3 * o)
    return {"model": model, "spec": spec, "t": t, "x": x, "speed": speed, "frf": frf}


def _variant(case: dict[str, Any], log_kz: float, log_cz: float) -> Any:
    from polywear_ros.programs.monitoring.frf import ModelFrf

    m = case["model"]
    items = m.rebuild_items()
    changed = m.with_parameters(
        track__kz_npm=float(items["track.kz_npm"]) * math.exp(log_kz),
        track__cz_nspm=float(items["track.cz_nspm"]) * math.exp(log_cz),
    )
    return ModelFrf(changed, "per_wheel", 0.5, 0.25).for_channel(case["spec"])


def test_delta_method_agrees_with_sampling_the_model(model_case: dict[str, Any]) -> None:
    """The first-order (log-linear) coefficients against inverting through sampled models.

    24 models drawn with kz 3 %, cz 8 % 1-sigma (the widened 1-sigma of a typical fit, D44);
    at the same draws every run-out agrees within 1.5 %, every resolved level within 0.3 dB.
    """
    c = model_case
    cov = np.diag([0.03**2, 0.08**2])
    pu = ParameterUncertainty(("track.kz_npm", "track.cz_nspm"), cov, "calibration")
    s = pu.steps
    steps = [_variant(c, s[0], 0.0), _variant(c, 0.0, s[1])]
    theta = np.random.default_rng(4).multivariate_normal(np.zeros(2), cov, 24)
    sampled = [_variant(c, a, b) for a, b in theta]
    groups = [((0,), c["frf"].for_channel(c["spec"]))]
    est = estimate_oor_groups(
        c["t"], c["x"][None], c["speed"], 0.625, groups, 40,
        frf_variants=[[f] for f in steps + sampled],
    )[0]  # fmt: skip
    variants = np.asarray(est.coefficient_variants_m)
    delta_est = replace(est, coefficient_variants_m=variants[:2])
    delta = model_coefficients(delta_est, pu, theta)
    exact = variants[2:]
    res = est.resolved
    assert res.sum() == 3
    grid = est.radius_deviation_m.size
    r_delta = _runouts(np.where(res, delta, 0.0), grid)
    r_exact = _runouts(np.where(res, exact, 0.0), grid)
    assert np.max(np.abs(r_delta / r_exact - 1.0)) < 0.015
    db = 20 * np.log10(np.abs(delta[:, res]) / np.abs(exact[:, res]))
    assert np.max(np.abs(db)) < 0.3
    # the model part is not negligible here: a stiffer track reads a smaller OOR
    assert np.ptp(r_exact) > 0.05 * est.runout_m
    iv = oor_interval(delta_est, parameters=pu)
    assert (
        iv.runout_lower_m
        < np.quantile(r_exact, 0.25)
        < np.quantile(r_exact, 0.75)
        < (iv.runout_upper_m)
    )


# --- the alert policy (D45) ------------------------------------------------------------------

WARN = 0.8
POLICIES = ("point", "upper_warn", "interval")
# (lower, point, upper) / limit -> the level under (point, upper_warn, interval)
TRUTH_TABLE = [
    ((0.10, 0.20, 0.30), (0, 0, 0)),  # healthy: nothing
    ((0.50, 0.70, 0.85), (0, 1, 1)),  # may be near the limit: WARN on the upper bound
    ((0.60, 0.85, 0.95), (1, 1, 1)),  # WARN every way
    ((0.70, 1.05, 1.40), (2, 2, 1)),  # over by the estimate, not beyond doubt
    ((1.01, 1.20, 1.40), (2, 2, 2)),  # over beyond doubt: ERROR every way
    ((0.90, 0.95, 1.10), (1, 1, 1)),  # the upper bound over the limit: at least WARN
    ((0.30, 0.78, 0.79), (0, 0, 0)),  # the upper bound just under the WARN fraction
]


@pytest.mark.parametrize(("ratios", "levels"), TRUTH_TABLE)
def test_alert_policy_truth_table(ratios: tuple[float, ...], levels: tuple[int, ...]) -> None:
    lo, pt, hi = ratios
    for policy, level in zip(POLICIES, levels, strict=True):
        assert alert_level(lo, pt, hi, WARN, policy) == level
        check = LimitCheck(0, "", 2e-4, pt * 2e-4, pt, WARN, 0, lo, hi, policy)
        assert AlertStateMachine("1L").update(check, 1.0).level == level
    # upper_warn never gives fewer alarms than point
    assert levels[1] >= levels[0]
    # evaluate() on the depot limit with such an interval gives the same levels
    limits = RunoutLimits(2e-4, WARN)
    oor = SimpleNamespace(runout_m=pt * 2e-4, order_level_db=np.full(3, np.nan))
    iv = SimpleNamespace(
        confidence=0.9,
        runout_lower_m=lo * 2e-4,
        runout_upper_m=hi * 2e-4,
        level_lower_db=np.full(3, np.nan),
        level_upper_db=np.full(3, np.nan),
    )
    for policy, level in zip(POLICIES, levels, strict=True):
        assert evaluate(oor, limits, 20.0, interval=iv, policy=policy).level == level
    assert evaluate(oor, limits, 20.0).level == levels[0]


def test_interval_policy_keeps_the_hysteresis() -> None:
    """An ERROR raised by the lower bound holds until the lower bound falls below 95 %."""
    m = AlertStateMachine("1L", hysteresis=0.05)

    def check(lo: float, hi: float) -> LimitCheck:
        return LimitCheck(0, "", 2e-4, 2e-4, 0.5 * (lo + hi), WARN, 0, lo, hi, "interval")

    assert m.update(check(1.02, 1.3), 1.0).level == 2
    assert m.update(check(0.97, 1.3), 2.0).level == 2  # held: above 0.95
    assert m.update(check(0.94, 1.3), 3.0).level == 1  # lower bound released, upper warns
    assert m.update(check(0.5, 0.78), 4.0).level == 1  # WARN held above 0.76
    assert m.update(check(0.5, 0.75), 5.0).level == 0


def test_unknown_policy_is_named() -> None:
    with pytest.raises(InputError, match="alert_policy"):
        alert_level(0.1, 0.2, 0.3, WARN, "median")


# --- messages ----------------------------------------------------------------------------------


def test_interval_fields_round_trip_and_older_records_read(tmp_path: Any) -> None:
    from polywear_ros.io import typestore as ts

    lo = np.linspace(-5, 20, 40)
    msg = ts.make_oor_profile(
        123, "1L", "estimated", np.zeros(8), lo + 1.0,
        runout_m=2e-4, runout_lower_m=1.7e-4, runout_upper_m=2.4e-4,
        level_lower_db=lo, level_upper_db=lo + 2.0, interval_confidence=0.9,
    )  # fmt: skip
    back = ts.deserialize(ts.serialize(msg), "polywear_msgs/msg/OorProfile")
    assert (back.runout_lower_m, back.runout_upper_m, back.interval_confidence) == (
        1.7e-4,
        2.4e-4,
        0.9,
    )
    assert np.array_equal(back.level_lower_db, lo)
    assert np.array_equal(back.level_upper_db, lo + 2.0)
    alert = ts.make_reprofiling_alert(
        5, "2R", 1, "upper bound", runout_lower_m=1e-4, runout_upper_m=1.7e-4,
        dominant_order_level_lower_db=30.0, dominant_order_level_upper_db=34.0,
        interval_confidence=0.9, model_id="calibrated track.kz_npm=1e8+-3e6",
    )  # fmt: skip
    back = ts.deserialize(ts.serialize(alert), "polywear_msgs/msg/ReprofilingAlert")
    assert back.model_id == "calibrated track.kz_npm=1e8+-3e6"
    assert (back.dominant_order_level_lower_db, back.runout_upper_m) == (30.0, 1.7e-4)
    # a record written before the fields were appended (the definition up to the mark)
    store = ts.get_typestore()
    for name in ("OorProfile", "ReprofilingAlert"):
        old_cls = store.types[f"polywear_msgs_before_appended/msg/{name}"]
        new = msg if name == "OorProfile" else alert
        fields = [f for f, _ in store.fielddefs[f"polywear_msgs_before_appended/msg/{name}"][1]]
        old = old_cls(*(getattr(new, f) for f in fields))
        raw = store.serialize_cdr(old, f"polywear_msgs_before_appended/msg/{name}")
        read = ts.deserialize(bytes(raw), f"polywear_msgs/msg/{name}")
        assert math.isnan(read.runout_lower_m)
        assert math.isnan(read.interval_confidence)
        assert read.wheel_id == new.wheel_id
    assert read.model_id == ""
    with pytest.raises(Exception, match="cannot deserialize"):
        ts.deserialize(b"\x00\x01\x00\x00\x01", "polywear_msgs/msg/OorProfile")


def test_node_builders_fill_the_interval_fields(ros_env: dict[str, str]) -> None:
    from rclpy.serialization import deserialize_message, serialize_message

    from polywear_ros.nodes.messages import (
        oor_profile_interval,
        oor_profile_message,
        reprofiling_alert_message,
    )
    from polywear_ros.programs.monitoring.alerts import Alert
    from polywear_ros.programs.monitoring.uncertainty import OorInterval

    iv = OorInterval(0.9, 1.5e-4, 2.5e-4, np.arange(4.0), np.arange(4.0) + 3,
                     "noise+calibration", 200)  # fmt: skip
    msg = oor_profile_message(
        stamp=_stamp(),
        frame_id="", wheel_id="1L", source="estimated", iteration=1, distance_m=0.0,
        nominal_radius_m=0.625, radius_deviation_m=np.zeros(8), order_level_db=np.arange(4.0),
        runout_m=2e-4, dominant_order=3, interval=iv,
    )  # fmt: skip
    back = deserialize_message(serialize_message(msg), type(msg))
    assert (back.runout_lower_m, back.runout_upper_m, back.interval_confidence) == (
        1.5e-4,
        2.5e-4,
        0.9,
    )
    assert list(back.level_upper_db) == [3.0, 4.0, 5.0, 6.0]
    none = oor_profile_message(
        stamp=_stamp(), frame_id="", wheel_id="1L", source="estimated", iteration=1,
        distance_m=0.0, nominal_radius_m=0.625, radius_deviation_m=np.zeros(8),
        order_level_db=np.arange(4.0), runout_m=2e-4, dominant_order=3,
    )  # fmt: skip
    assert math.isnan(none.runout_lower_m)
    assert len(none.level_lower_db) == 0
    # the monitor reads a received profile's interval back
    got = oor_profile_interval(back)
    assert got is not None
    assert (got.runout_lower_m, got.runout_upper_m, got.confidence) == (1.5e-4, 2.5e-4, 0.9)
    assert list(got.level_upper_db) == [3.0, 4.0, 5.0, 6.0]
    assert oor_profile_interval(deserialize_message(serialize_message(none), type(none))) is None
    # a publisher that does not know the appended fields leaves them at the defaults (0.0):
    # no interval, so its profile is judged by its point (it must not be rejected)
    plain = type(none)()
    plain.runout_m = 3e-4
    assert (plain.runout_lower_m, plain.interval_confidence) == (0.0, 0.0)
    assert oor_profile_interval(plain) is None
    alert = Alert(
        "1L", 1, "upper bound", 2.0, runout_m=2e-4, runout_lower_m=1.5e-4,
        runout_upper_m=2.5e-4, dominant_order_level_lower_db=40.0,
        dominant_order_level_upper_db=44.0, interval_confidence=0.9, model_id="calibrated x",
    )  # fmt: skip
    m = reprofiling_alert_message(alert, stamp=_stamp(), frame_id="")
    back = deserialize_message(serialize_message(m), type(m))
    assert (back.runout_lower_m, back.runout_upper_m) == (1.5e-4, 2.5e-4)
    assert (back.dominant_order_level_lower_db, back.dominant_order_level_upper_db) == (40, 44)
    assert back.model_id == "calibrated x"
    assert back.interval_confidence == 0.9


def _stamp() -> Any:
    from builtin_interfaces.msg import Time

    return Time(sec=1, nanosec=0)


# --- the pipeline: every update carries its interval ---------------------------------------


def _run_synthetic(**overrides: Any) -> Any:
    import monitor_synth as ms

    from polywear_ros.programs.monitoring.config import MonitorConfig
    from polywear_ros.programs.monitoring.pipeline import MonitorPipeline

    cfg = MonitorConfig(
        frf_kind="analytic_sdof", frf_f0_hz=ms.F0_HZ, frf_zeta=ms.ZETA,
        online_calibration=False, rotation_source="speed", fault_detection=False, **overrides,
    )  # fmt: skip
    pipe = MonitorPipeline(cfg)
    data = ms.acceleration(4.0, seed=3)
    per = round(ms.BLOCK_S * ms.RATE_HZ)
    for k in range(data.shape[1] // per):
        pipe.process_block(
            list(ms.CHANNELS), data[:, k * per : (k + 1) * per], ms.RATE_HZ, k * ms.BLOCK_S,
            ms.SPEED_MPS, ms.SPEED_MPS * k * ms.BLOCK_S,
        )  # fmt: skip
    return pipe


def test_pipeline_updates_carry_intervals_into_alerts_and_store_records() -> None:
    import monitor_synth as ms

    from polywear_ros.programs.fleet.records import estimate_record

    pipe = _run_synthetic()
    assert set(pipe.latest) == set(ms.WHEELS)  # the angle from the speed: every wheel
    for wheel, upd in pipe.latest.items():
        iv = upd.interval
        assert iv is not None
        assert iv.source == "noise"  # the analytic FRF has no model parameters
        assert iv.runout_lower_m <= upd.runout_m <= iv.runout_upper_m
        assert upd.alert.runout_lower_m == iv.runout_lower_m
        assert upd.alert.interval_confidence == 0.9
        rec = estimate_record(upd, "v1", "bag:x", 100.0)
        assert (rec.runout_low_m, rec.runout_high_m) == (iv.runout_lower_m, iv.runout_upper_m)
        if wheel in ms.POLYGON_WHEELS:
            truth = ms.POLYGON_RUNOUT_M
            assert iv.runout_lower_m <= truth * 1.02
            assert iv.runout_upper_m >= truth * 0.98
    off = _run_synthetic(intervals=False)
    assert all(u.interval is None for u in off.latest.values())
    assert all(math.isnan(u.alert.runout_lower_m) for u in off.latest.values())
    # the same run-outs either way (the intervals change no estimate)
    assert {w: u.runout_m for w, u in off.latest.items()} == {
        w: u.runout_m for w, u in pipe.latest.items()
    }


def test_runouts_of_a_few_orders_match_the_profile_of_the_estimate() -> None:
    """The draws' run-out (a product with the resolved orders' sines) is the FFT profile's.

    The reference is the plain inverse FFT of the estimate (profile_from_coefficients).
    """
    from polywear_ros.programs.monitoring.estimate import profile_from_coefficients
    from polywear_ros.programs.monitoring.uncertainty import _runouts_of

    rng = np.random.default_rng(2)
    coef = np.zeros((5, 40), dtype=complex)
    orders = np.array([3, 17, 18, 19, 33])
    coef[:, orders - 1] = rng.normal(size=(5, 5)) + 1j * rng.normal(size=(5, 5))
    for grid in (1024, 4096):
        ref = [np.ptp(profile_from_coefficients(c, grid)) for c in coef]
        assert np.allclose(_runouts_of(coef[:, orders - 1], orders, grid), ref, rtol=1e-12)
        assert np.allclose(_runouts(coef, grid), ref, rtol=1e-12)


def test_external_oor_with_an_interval_follows_the_policy() -> None:
    """An OorProfile's interval (process_oor) is judged as the pipeline's own estimates."""
    from polywear_ros.programs.monitoring.config import MonitorConfig
    from polywear_ros.programs.monitoring.pipeline import MonitorPipeline
    from polywear_ros.programs.monitoring.uncertainty import OorInterval

    levels = np.full(40, np.nan)
    iv = OorInterval(0.9, 1.7e-4, 2.4e-4, np.full(40, np.nan), np.full(40, np.nan), "external", 0)
    for policy, level in (("interval", 1), ("point", 2), ("upper_warn", 2)):
        pipe = MonitorPipeline(
            MonitorConfig(frf_kind="analytic_sdof", online_calibration=False, alert_policy=policy)
        )
        upd = pipe.process_oor("1L", 2.1e-4, levels, 0, 1.0, interval=iv)
        assert upd.alert.level == level
        assert upd.alert.runout_upper_m == 2.4e-4
        without = pipe.process_oor("1R", 2.1e-4, levels, 0, 1.0)
        assert without.alert.level == 2  # no interval: the point under both policies
    with pytest.raises(InputError, match="runout_m"):
        pipe.process_oor("1L", 3e-4, levels, 0, 2.0, interval=iv)
    bad = replace(iv, level_lower_db=np.zeros(3))
    with pytest.raises(InputError, match="level_lower_db"):
        pipe.process_oor("1L", 2.1e-4, levels, 0, 2.0, interval=bad)


def test_demo_report_draws_the_intervals(tmp_path: Any) -> None:
    """The demo page's wheel figure takes the OorProfiles' interval fields (error bars, band)."""
    from matplotlib.image import imread

    from polywear_ros.cli.demo import _report, _Taps
    from polywear_ros.io import typestore as ts
    from polywear_ros.programs.monitoring.estimate import profile_from_coefficients

    coef = np.zeros(40, dtype=complex)
    coef[16:21] = 1e-4j
    prof = profile_from_coefficients(coef)
    levels = np.full(40, -10.0)
    levels[16:21] = 40.0
    profiles = [
        ts.make_oor_profile(
            k,
            "1L",
            "estimated",
            prof,
            levels,
            runout_m=2e-4,
            dominant_order=19,
            runout_lower_m=1.8e-4,
            runout_upper_m=2.3e-4,
            level_lower_db=levels - 1.5,
            level_upper_db=levels + 1.0,
            interval_confidence=0.9,
        )
        for k in range(3)
    ]
    taps = _Taps(profiles={"1L": profiles})
    page = _report(
        tmp_path / "out", ("1L",), taps, [], true_profiles={"1L": prof}, notes=[], subtitle="t"
    ).read_text(encoding="utf-8")
    assert "Error bars: each resolved order" in page
    png = imread(tmp_path / "out" / "wheel_1L.png")

    # error bars in tab:red (0.84, 0.15, 0.16), not the ISO line's pure red (1, 0, 0)
    def tab_red(png: np.ndarray) -> int:
        r, g, b = png[..., 0], png[..., 1], png[..., 2]
        return int(np.sum((np.abs(r - 0.84) < 0.05) & (np.abs(g - 0.15) < 0.05) & (b < 0.25)))

    assert tab_red(png) > 60  # five bars
    # the same without interval fields (an older profile): no error bars
    plain = [
        ts.make_oor_profile(k, "1L", "estimated", prof, levels, runout_m=2e-4, dominant_order=19)
        for k in range(3)
    ]
    _report(
        tmp_path / "plain",
        ("1L",),
        _Taps(profiles={"1L": plain}),
        [],
        true_profiles={"1L": prof},
        notes=[],
        subtitle="t",
    )
    assert tab_red(imread(tmp_path / "plain" / "wheel_1L.png")) < 5
