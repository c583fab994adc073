"""Tests of monitoring.reference: bands, window levels, the reference spread, the excess, the cache.

The band levels are checked against the mean square of a sine (A^2 / 2) and of white noise
(sigma^2 times the band's share of the Nyquist band); z and the excess against their
definitions computed by hand from plain numpy. The acceptance over random perturbed scenarios is
test/test_monitoring_reference_acceptance.py.
"""

from __future__ import annotations

import math
import threading
from typing import Any

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.compare import third_octave_bands_hz
from polywear_ros.programs.monitoring.reference import (
    PERTURBED_PARAMETERS,
    RULE_CROSS_CHANNEL,
    ReferenceCache,
    ReferenceComparator,
    ReferenceTrackClass,
    compare_channels_with_reference,
    compare_with_reference,
    comparison_bands,
    reference_from_records,
    window_band_levels,
)

FS = 5000.0
V = 70.0 / 3.6
R0 = 0.625
F_ROT = V / (2 * math.pi * R0)


def test_bands_are_the_third_octaves_and_the_order_bands() -> None:
    b = comparison_bands(V, R0, FS, f_min_hz=5.0, max_order=40)
    k, _, lo, _ = third_octave_bands_hz(5.0, 2500.0)
    third = np.array([x == "third_octave" for x in b.kind])
    np.testing.assert_array_equal(b.number[third], k)
    np.testing.assert_allclose(b.lower_hz[third], lo)
    orders = b.number[~third]
    np.testing.assert_array_equal(orders, np.arange(1, 41))
    np.testing.assert_allclose(b.centre_hz[~third], orders * F_ROT)
    np.testing.assert_allclose(b.upper_hz[~third] - b.lower_hz[~third], F_ROT)
    assert b.label[int(np.flatnonzero(~third)[18])] == "order 19"
    # at a low rate the orders above Nyquist are left out
    low = comparison_bands(V, R0, 200.0, max_order=40)
    assert max(n for kind, n in zip(low.kind, low.number, strict=True) if kind == "order") == 19


def test_sine_level_in_its_order_band_and_third_octave() -> None:
    amp, order = 2.0, 19
    t = np.arange(int(8 * FS)) / FS
    x = amp * np.sin(2 * np.pi * order * F_ROT * t)
    b = comparison_bands(V, R0, FS)
    lv = window_band_levels(x[None, :], FS, 2.0, b)
    assert lv.shape == (1, 7, b.size)  # 8 s in half-overlapping 2 s windows
    i_order = b.label.index("order 19")
    f = order * F_ROT  # 94.1 Hz: the 100 Hz one-third octave band (89.1-112.2 Hz)
    i_third = next(
        i
        for i in range(b.size)
        if b.kind[i] == "third_octave" and b.lower_hz[i] <= f < b.upper_hz[i]
    )
    expected = 10 * math.log10(amp**2 / 2)
    np.testing.assert_allclose(lv[0, :, i_order], expected, atol=0.1)
    np.testing.assert_allclose(lv[0, :, i_third], expected, atol=0.1)
    assert b.number[i_third] == 20


def test_white_noise_mean_level_and_spread() -> None:
    rng = np.random.default_rng(3)
    sigma = 0.5
    records = [rng.normal(0, sigma, (2, int(6 * FS))) for _ in range(4)]
    ref = reference_from_records(records, ("a", "b"), FS, V, radius_m=R0)
    share = (ref.bands.upper_hz - ref.bands.lower_hz) / (FS / 2)
    expected = 10 * np.log10(sigma**2 * share)
    # bands of >= 20 Welch lines (1 Hz apart): the mean of the dB level sits a little under the
    # level of the mean (Jensen) and scatters by a few tenths of a dB
    wide = (ref.bands.upper_hz - ref.bands.lower_hz) >= 20.0
    assert wide.sum() >= 14  # the one-third octaves from 100 Hz up
    np.testing.assert_allclose(
        ref.mean_db[:, wide], np.broadcast_to(expected[wide], (2, wide.sum())), atol=0.6
    )
    assert ref.n_windows == 4 * 5
    assert np.all(ref.spread_db >= ReferenceTrackClass().min_spread_db)
    np.testing.assert_allclose(ref.upper_db, ref.mean_db + ref.k_sigma * ref.spread_db)


def test_z_and_excess_by_hand_and_a_polygon_line_is_above() -> None:
    rng = np.random.default_rng(5)
    sigma = 0.3
    records = [rng.normal(0, sigma, (1, int(8 * FS))) for _ in range(3)]
    ref = reference_from_records(records, ("axle2_left_z",), FS, V, radius_m=R0)
    t = np.arange(int(2 * FS)) / FS
    healthy = rng.normal(0, sigma, t.size)
    c = compare_with_reference(healthy, FS, V, "axle2_left_z", ref, radius_m=R0)
    levels = window_band_levels(healthy[None, :], FS, 2.0, c.bands)[0, 0]
    z = (levels - ref.mean_db[0]) / ref.spread_db[0]
    np.testing.assert_allclose(c.z, z)
    np.testing.assert_allclose(
        c.excess_db, levels - ref.mean_db[0] - ref.k_sigma * ref.spread_db[0]
    )
    assert not c.any_above
    polygon = healthy + 1.0 * np.sin(2 * np.pi * 19 * F_ROT * t)
    p = compare_with_reference(polygon, FS, V, "axle2_left_z", ref, radius_m=R0)
    assert p.above[p.bands.label.index("order 19")]
    assert not p.above[p.bands.label.index("order 5")]
    doc = p.to_dict()
    assert doc["any_above"] is True
    assert {"kind", "label", "centre_hz", "z", "excess_db", "above"} <= set(doc["bands"][0])


def test_order_bands_follow_the_measured_speed() -> None:
    """A line at order 19 of a 3 % faster run is still in the order-19 band (reference at V)."""
    rng = np.random.default_rng(8)
    records = [rng.normal(0, 0.3, (1, int(8 * FS))) for _ in range(3)]
    ref = reference_from_records(records, ("x",), FS, V, radius_m=R0)
    v = 1.03 * V
    t = np.arange(int(2 * FS)) / FS
    x = 0.01 * rng.normal(size=t.size) + np.sin(2 * np.pi * 19 * v / (2 * math.pi * R0) * t)
    c = compare_with_reference(x, FS, v, "x", ref, radius_m=R0)
    i = int(np.argmax(np.where(np.array(c.bands.kind) == "order", c.measured_db, -np.inf)))
    assert c.bands.label[i] == "order 19"


def test_track_class_offsets_and_latin_hypercube() -> None:
    tc = ReferenceTrackClass(roughness_offset_db=5.0, roughness_range_db=10.0, seeds=8)
    np.testing.assert_allclose(tc.roughness_offsets_db(), 0.625 + 1.25 * np.arange(8))
    factors = tc.parameter_factors()
    strata = 0.7 + (np.arange(8) + 0.5) * 0.6 / 8
    for name in PERTURBED_PARAMETERS:
        np.testing.assert_allclose(sorted(f[name] for f in factors), strata)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("seeds", 1),
        ("roughness_range_db", -1.0),
        ("parameter_spread", 1.0),
        ("bin_width", 0.0),
        ("k_relative", 0.0),
        ("k_shared", float("nan")),
    ],
)
def test_track_class_rejects_bad_values(field: str, value: float) -> None:
    kwargs: dict[str, Any] = {field: value}
    with pytest.raises(InputError, match=field):
        ReferenceTrackClass(**kwargs)


def test_cache_bins_are_geometric() -> None:
    cache = ReferenceCache(None, ReferenceTrackClass(bin_width=0.04))
    for v in (13.9, 19.44, 25.0, 33.3):
        c = cache.bin_speed_mps(v)
        assert abs(c / v - 1) <= 0.0201
    # neighbouring speeds inside one bin share it; the bins are 4 % apart
    assert cache.bin_speed_mps(19.44) == cache.bin_speed_mps(19.44 * 1.001)
    a, b = cache.bin_speed_mps(19.44), cache.bin_speed_mps(19.44 * 1.05)
    assert b / a == pytest.approx(1.04, rel=1e-9) or b / a == pytest.approx(1.04**2, rel=1e-9)


def test_bad_inputs_are_named() -> None:
    rng = np.random.default_rng(1)
    ref = reference_from_records([rng.normal(size=(1, int(6 * FS)))], ("x",), FS, V, radius_m=R0)
    with pytest.raises(InputError, match="channel"):
        compare_with_reference(rng.normal(size=int(2 * FS)), FS, V, "y", ref, radius_m=R0)
    with pytest.raises(InputError, match="measured_mps2"):
        compare_with_reference(rng.normal(size=100), FS, V, "x", ref, radius_m=R0)
    with pytest.raises(InputError, match="records"):
        reference_from_records([rng.normal(size=(1, 100))], ("x",), FS, V, radius_m=R0)
    with pytest.raises(InputError, match="speed_mps"):
        comparison_bands(-1.0, R0, FS)


class _NoiseCache(ReferenceCache):
    """A cache of white-noise references: the comparator's buffering, not the physics.

    The simulated reference itself is the acceptance test's.
    """

    def __init__(self) -> None:
        super().__init__(None, ReferenceTrackClass())
        self.calls = 0

    def get(self, speed_mps: float, sample_rate_hz: float | None = None) -> Any:
        key = self._key(speed_mps, FS if sample_rate_hz is None else sample_rate_hz)
        if key not in self._cache:
            self.calls += 1
            rng = np.random.default_rng(self.calls)
            recs = [rng.normal(0, 0.3, (3, int(6 * FS))) for _ in range(2)]
            self._cache[key] = reference_from_records(
                recs, CHANNELS, FS, self.bin_speed_mps(speed_mps), radius_m=R0
            )
        return self._cache[key]


CHANNELS = ("axle1_left_z", "axle1_right_z", "axle2_left_z")


@pytest.mark.parametrize("background", [False, True])
def test_comparator_joins_blocks_into_windows_and_waits_for_the_reference(
    background: bool,
) -> None:
    cache = _NoiseCache()
    comp = ReferenceComparator(cache, radius_m=R0, background=background)
    rng = np.random.default_rng(2)
    out = []
    for _ in range(40):  # 4 s of 0.1 s blocks: two 2 s windows
        out += comp.add(CHANNELS, rng.normal(0, 0.3, (3, 500)), FS, V)
    if background:
        for _ in range(200):  # the thread builds the bin; poll until it is there
            if cache.has(V):
                break
            threading.Event().wait(0.05)
        out += comp.flush()
    assert cache.calls == 1  # one bin for both windows
    assert [c.channel for c in out] == list(CHANNELS) * 2
    assert all(c.n_windows == 1 and not c.any_above for c in out)
    # blocks of another speed bin start a new reference; bad blocks are dropped
    assert comp.add(CHANNELS, np.full((3, 500), np.nan), FS, V) == []
    assert comp.add(CHANNELS, rng.normal(size=(3, 500)), FS, -1.0) == []


class _BlockingCache(_NoiseCache):
    """A cache whose simulation waits for the test (a bin that is still running)."""

    def __init__(self) -> None:
        super().__init__()
        self.release = threading.Event()
        self.started = threading.Event()

    def get(self, speed_mps: float, sample_rate_hz: float | None = None) -> Any:
        self.started.set()
        self.release.wait(10.0)
        return super().get(speed_mps, sample_rate_hz)


def test_close_waits_for_the_running_bin_and_starts_no_other() -> None:
    # a thread still simulating while the interpreter finalizes can crash it: close() (the
    # node's shutdown, a test's teardown) waits for the running bin, and a closed comparator
    # starts none
    cache = _BlockingCache()
    comp = ReferenceComparator(cache, radius_m=R0, background=True)
    comp.warm([V], FS)
    assert cache.started.wait(10.0)
    (thread,) = comp._threads
    comp.close(timeout_s=0.05)  # the bin is still running: close returns after its timeout
    assert thread.is_alive()
    cache.release.set()
    comp.close(timeout_s=10.0)
    assert not thread.is_alive()
    assert cache.calls == 1
    comp.warm([2 * V], FS)  # closed: no new bin is started
    assert comp._threads == []
    assert cache.calls == 1


BOXES = ("axle1_left_z", "axle1_right_z", "axle2_left_z", "axle2_right_z", "frame1_z")


def test_decision_rule_cross_channel_with_three_boxes_track_class_below() -> None:
    """D46: z_rel > k_relative or z > k_shared with >= 3 axle boxes, else z > k_sigma."""
    rng = np.random.default_rng(11)
    recs = [rng.normal(0, 0.3, (5, int(6 * FS))) for _ in range(3)]
    ref = reference_from_records(recs, BOXES, FS, V, radius_m=R0)
    assert (ref.k_relative, ref.k_shared, ref.k_sigma) == (7.0, 5.0, 3.5)
    t = np.arange(int(2 * FS)) / FS
    x = rng.normal(0, 0.3, (5, t.size))
    x[1] += 0.5 * np.sin(2 * np.pi * 19 * F_ROT * t)  # a polygon line on one box
    x[:4] *= 10 ** (4.0 / 20)  # every box 4 dB louder than the reference (a rougher rail)
    out = compare_channels_with_reference(x, BOXES, FS, V, ref, radius_m=R0)
    j = out[0].bands.label.index("order 19")
    for c in out[:4]:
        assert c.rule == RULE_CROSS_CHANNEL
        # the rule recomputed from the reported z values
        expected = (np.nan_to_num(c.z_relative, nan=-np.inf) > 7.0) | (c.z > 5.0)
        np.testing.assert_array_equal(c.above, expected)
        np.testing.assert_array_equal(c.above_track_class, c.z > 3.5)
    # the common 4 dB lifts the track-class z (spread about 1 dB) of every box, not the cross one
    assert all(c.above_track_class.sum() > 10 for c in out[:4])
    assert out[1].above[j]
    assert out[1].z_relative[j] > 7.0
    assert not any(c.above[j] for i, c in enumerate(out[:4]) if i != 1)
    assert out[4].rule == "track-class (not an axle box)"
    doc = out[1].to_dict()
    assert doc["rule"] == RULE_CROSS_CHANNEL
    assert doc["k_relative"] == 7.0
    assert doc["bands"][j]["above"] is True
    assert doc["bands"][j]["z_relative"] > 7.0
    # two axle boxes: no cross-channel z, D41's rule, and the comparison says why
    two = compare_channels_with_reference(x[:2], BOXES[:2], FS, V, ref, radius_m=R0)
    for c in two:
        assert c.rule == "track-class (fewer than 3 axle boxes: 2)"
        assert np.all(np.isnan(c.z_relative))
        np.testing.assert_array_equal(c.above, c.z > 3.5)
        assert math.isnan(c.k_relative)
    alone = compare_with_reference(x[1], FS, V, BOXES[1], ref, radius_m=R0)
    assert alone.rule == "track-class (one channel compared alone)"


def test_the_rule_survives_the_message_and_the_demo_report() -> None:
    """AccelerationComparison carries z_relative and band_above; the demo rebuilds the rule."""
    from polywear_ros.cli.demo import reference_comparison_of_message
    from polywear_ros.nodes.messages import reference_comparison_message

    rng = np.random.default_rng(5)
    ref = reference_from_records(
        [rng.normal(0, 0.3, (5, int(6 * FS))) for _ in range(3)], BOXES, FS, V, radius_m=R0
    )
    x = rng.normal(0, 0.3, (5, int(2 * FS)))
    x[2] += 0.5 * np.sin(2 * np.pi * 23 * F_ROT * np.arange(x.shape[1]) / FS)
    for c in compare_channels_with_reference(x, BOXES, FS, V, ref, radius_m=R0):
        back = reference_comparison_of_message(reference_comparison_message(c, stamp=None))
        assert back.rule == c.rule
        np.testing.assert_array_equal(back.above, c.above)
        np.testing.assert_array_equal(back.above_track_class, c.above_track_class)
        np.testing.assert_allclose(back.z_relative, c.z_relative, equal_nan=True)
        assert back.k_relative == pytest.approx(c.k_relative, nan_ok=True)
