"""The OOR trust rule (issue 15 item 6, D50) and the latched per-wheel history, as library calls.

The levels are checked against the limit by hand: with a 0.2 mm depot limit and a WARN fraction
of 0.8, 0.30 mm is ERROR (>= 0.2 mm), 0.17 mm WARN (>= 0.16 mm) and 0 OK. The latched history is
checked against a plain model of a KEEP_LAST writer: a deque of the last ``depth`` samples.
"""

from __future__ import annotations

from collections import deque
from typing import Any

import monitor_synth as ms
import numpy as np
import pytest

from polywear_ros.nodes.latched import LatchedPerKeyPublisher
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline
from polywear_ros.programs.monitoring.trust import (
    qualified_node_name,
    untrusted_oor_decision,
    untrusted_publishers,
)

OK, WARN, ERROR = 0, 1, 2
LEVELS = np.zeros(20)


def _pipeline() -> MonitorPipeline:
    cfg = MonitorConfig(
        frf_kind="analytic_sdof",
        frf_f0_hz=ms.F0_HZ,
        frf_zeta=ms.ZETA,
        depot_runout_limit_m=2.0e-4,
        warn_fraction=0.8,
    )
    return MonitorPipeline(cfg)


def _feed(pipe: MonitorPipeline, wheel: str, runout_m: float, t: float, *, trusted: bool) -> int:
    """Feed a profile through the rule as the monitor does; the wheel's level after it."""
    if not trusted:
        decision = pipe.oor_trust_decision(wheel, runout_m, LEVELS, 5, 20.0)
        if not decision.accepted:
            return int(pipe.states()[wheel].level)
    upd = pipe.process_oor(wheel, runout_m, LEVELS, 5, t, 20.0, float(t), trusted=trusted)
    return int(upd.alert.level)


def test_untrusted_profile_cannot_lower_a_trusted_error() -> None:
    pipe = _pipeline()
    assert _feed(pipe, "2L", 3.0e-4, 1.0, trusted=True) == ERROR
    # the rogue profile: run-out 0, over and over
    for t in range(2, 32):
        assert _feed(pipe, "2L", 0.0, float(t), trusted=False) == ERROR
    decision = pipe.oor_trust_decision("2L", 0.0, LEVELS, 5, 20.0)
    assert not decision.accepted
    assert (decision.profile_level, decision.trusted_level) == (OK, ERROR)
    assert "may not lower" in decision.reason
    # a trusted profile (the allow-listed oor_estimator) lowers it
    assert _feed(pipe, "2L", 0.0, 40.0, trusted=True) == OK


def test_untrusted_profile_may_raise_and_a_trusted_one_decides_again() -> None:
    pipe = _pipeline()
    assert _feed(pipe, "1R", 0.5e-4, 1.0, trusted=True) == OK
    assert _feed(pipe, "1R", 1.7e-4, 2.0, trusted=False) == WARN  # raised
    assert _feed(pipe, "1R", 3.0e-4, 3.0, trusted=False) == ERROR  # raised
    # the raise did not move the trusted level: an untrusted OK is above the trusted OK
    assert pipe.oor_trust_decision("1R", 0.0, LEVELS, 5, 20.0).accepted
    assert _feed(pipe, "1R", 0.5e-4, 4.0, trusted=True) == OK


def test_untrusted_warn_cannot_lower_error_but_a_wheel_without_trusted_data_takes_it() -> None:
    pipe = _pipeline()
    _feed(pipe, "3L", 3.0e-4, 1.0, trusted=True)
    assert _feed(pipe, "3L", 1.7e-4, 2.0, trusted=False) == ERROR
    # no trusted evidence for 4R yet: nothing to protect
    decision = pipe.oor_trust_decision("4R", 0.0, LEVELS, 5, 20.0)
    assert decision.accepted
    assert decision.trusted_level is None


def test_restored_state_is_the_trusted_level(tmp_path: Any) -> None:
    log = tmp_path / "alerts.jsonl"
    cfg = MonitorConfig(
        frf_kind="analytic_sdof", frf_f0_hz=ms.F0_HZ, frf_zeta=ms.ZETA, alert_log=str(log)
    )
    first = MonitorPipeline(cfg)
    first.process_oor("2R", 3.0e-4, LEVELS, 5, 1.0, 20.0, 1.0)
    first.close()
    again = MonitorPipeline(cfg)
    assert not again.oor_trust_decision("2R", 0.0, LEVELS, 5, 20.0).accepted
    again.close()


def test_decision_table() -> None:
    for trusted in (OK, WARN, ERROR):
        for level in (OK, WARN, ERROR):
            assert untrusted_oor_decision("1L", level, trusted).accepted is (level >= trusted)
    assert untrusted_oor_decision("1L", OK, None).accepted


def test_publishers_not_on_the_allow_list() -> None:
    pubs = [("oor_estimator", "/"), ("rogue", "/"), ("oor_estimator", "/train2")]
    assert untrusted_publishers(pubs, ["oor_estimator"], "/") == [
        "/rogue",
        "/train2/oor_estimator",
    ]
    # bare names resolve in the monitor's namespace, /-names are fully qualified
    assert untrusted_publishers(pubs, ["oor_estimator", "/rogue"], "/train2") == ["/oor_estimator"]
    assert untrusted_publishers([("a", "/x/y/")], ["/x/y/a"]) == []
    assert qualified_node_name("monitor", "/") == "/monitor"


class _History:
    """A KEEP_LAST writer history: the last ``depth`` samples (what a late joiner gets)."""

    def __init__(self, depth: int) -> None:
        self.samples: deque[tuple[str, int]] = deque(maxlen=depth)
        self.sent = 0

    def publish(self, msg: tuple[str, int]) -> None:
        self.samples.append(msg)
        self.sent += 1

    def latest(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for key, value in self.samples:
            out[key] = max(out.get(key, -1), value)
        return out


@pytest.mark.parametrize("depth", [2, 10, 100])
def test_latched_history_holds_every_keys_latest(depth: int) -> None:
    rng = np.random.default_rng(depth)
    history = _History(depth)
    pub = LatchedPerKeyPublisher(history, depth=depth)
    keys = [f"{a}{s}" for a in range(1, 9) for s in "LR"][: depth - 1]
    latest: dict[str, int] = {}
    # bursts of one key (the issue: 100 profiles of 3L), then round robins, at random
    sequence = [keys[-1]] * (3 * depth) + list(rng.choice(keys, size=2000))
    for i, key in enumerate(sequence):
        latest[key] = i
        pub.publish(key, (key, i))
        assert history.latest() == latest
    assert (pub.republished > 0) is (len(keys) > 1)


def test_latched_round_robin_needs_no_republication() -> None:
    history = _History(100)
    pub = LatchedPerKeyPublisher(history, depth=100)
    for i in range(1000):
        pub.publish(str(i % 8), (str(i % 8), i))
    assert pub.republished == 0
    assert history.sent == 1000


def test_without_it_a_burst_pushes_the_other_wheels_out() -> None:
    # the negative control: the plain writer history loses 1L and 2L (the case)
    history = _History(100)
    for i, key in enumerate(["1L", "2L"] + ["3L"] * 100):
        history.publish((key, i))
    assert set(history.latest()) == {"3L"}
