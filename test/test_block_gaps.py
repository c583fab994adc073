"""Lost blocks counted from the blocks' time line (D48), against the true loss of a generator.

A generator sends contiguous blocks (stamp of block k = t0 + k * n / fs, plus a stamp jitter
of up to 20 % of a block) and drops a random set; the counter sees only what is kept. The
true loss is the generator's count of dropped blocks before the last kept one (the trailing
ones cannot be seen: the stated lower bound). The expected counts are recomputed here with a
plain loop over the kept indices (runs of missing indices), not with the counter's rule.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from polywear_ros.programs.monitoring.block_gaps import BlockGapCounter

TOPIC = "/polywear/axlebox/measured"
CH = ("axle1_left_z", "axle1_right_z")


def _stamps(n_blocks: int, samples: int, rate: float, jitter: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    block_s = samples / rate
    return 1.7e9 + np.arange(n_blocks) * block_s + rng.uniform(-jitter, jitter, n_blocks) * block_s


def _runs(kept: list[int]) -> list[int]:
    """Lengths of the runs of missing indices between kept ones (plain loop)."""
    return [b - a - 1 for a, b in itertools.pairwise(kept) if b - a > 1]


@pytest.mark.parametrize(("samples", "rate"), [(500, 5000.0), (1024, 51200.0), (37, 50.0)])
def test_random_drops_counted_exactly(samples: int, rate: float) -> None:
    rng = np.random.default_rng(samples)
    stamps = _stamps(3000, samples, rate, 0.2, samples)
    kept = sorted(int(i) for i in np.flatnonzero(rng.random(3000) > 0.3))
    counter = BlockGapCounter()
    gaps = [counter.observe(TOPIC, CH, float(stamps[i]), samples, rate) for i in kept]
    runs = _runs(kept)
    state = counter.stream(TOPIC, CH)
    assert state is not None
    assert state.received == len(kept)
    assert state.lost == sum(runs) == kept[-1] + 1 - kept[0] - len(kept)
    assert state.gaps == len(runs)
    assert [g.blocks for g in gaps if g is not None] == runs
    assert state.restarts == 0
    assert counter.totals(TOPIC) == (len(kept), sum(runs), len(runs))


@given(
    drop=st.lists(st.booleans(), min_size=2, max_size=300),
    jitter=st.floats(0.0, 0.24),
    seed=st.integers(0, 2**16),
)
def test_any_drop_pattern(drop: list[bool], jitter: float, seed: int) -> None:
    stamps = _stamps(len(drop), 500, 5000.0, jitter, seed)
    kept = [i for i, d in enumerate(drop) if not d]
    counter = BlockGapCounter()
    for i in kept:
        counter.observe(TOPIC, CH, float(stamps[i]), 500, 5000.0)
    received, lost, gaps = counter.totals(TOPIC)
    assert received == len(kept)
    assert lost == sum(_runs(kept))
    assert gaps == len(_runs(kept))


def test_restart_is_not_a_loss_and_streams_are_apart() -> None:
    counter = BlockGapCounter()
    block_s = 0.1
    for k in range(10):
        counter.observe(TOPIC, CH, 100.0 + k * block_s, 500, 5000.0)
    for k in range(5):  # the replay starts again (loop)
        counter.observe(TOPIC, CH, 100.0 + k * block_s, 500, 5000.0)
    other = ("axle2_left_z",)
    for k in (0, 1, 4):  # a second sensor group on the same topic, two blocks lost
        counter.observe(TOPIC, other, 100.0 + k * block_s, 500, 5000.0)
    first, second = counter.stream(TOPIC, CH), counter.stream(TOPIC, other)
    assert first is not None
    assert second is not None
    assert (first.received, first.lost, first.restarts) == (15, 0, 1)
    assert (second.received, second.lost, second.last_gap_blocks) == (3, 2, 2)
    assert math.isclose(second.last_gap_s, 2 * block_s)
    assert second.stream == f"{TOPIC} [axle2_left_z +0]"


def test_invalid_blocks_are_ignored_and_streams_bounded() -> None:
    counter = BlockGapCounter(max_streams=4)
    for bad in ((math.nan, 500, 5000.0), (1.0, 0, 5000.0), (1.0, 500, 0.0), (1.0, 5, math.inf)):
        assert counter.observe(TOPIC, CH, *bad) is None
    assert counter.ignored == 4
    assert counter.streams() == []
    for k in range(10):
        counter.observe(f"/t{k}", CH, 0.0, 10, 100.0)
        counter.observe(f"/t{k}", CH, 0.5, 10, 100.0)  # 4 blocks lost each
    assert len(counter.streams()) == 4
    assert [s.topic for s in counter.streams()] == ["/t6", "/t7", "/t8", "/t9"]
    assert counter.forgotten_received == 12
    assert counter.forgotten_lost == 24
    with pytest.raises(ValueError, match="max_streams"):
        BlockGapCounter(max_streams=0)
