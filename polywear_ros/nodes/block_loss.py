"""Lost blocks at a node's block subscriptions, reported on /diagnostics (D48).

:class:`BlockLossReporter` feeds every received ``AxleBoxAcceleration`` to a
:class:`~polywear_ros.programs.monitoring.block_gaps.BlockGapCounter` and, on a gap, logs a
warning and sets the status ``<node>: blocks <topic>`` to WARN with the counts: ``lost_blocks``,
``gaps``, ``received_blocks``, the last gap (``last_gap_blocks``, ``last_gap_s``,
``last_gap_at_s``), ``last_block_stamp_s``, ``restarts`` and the ``stream``. The status goes back
to OK once ``hold_s`` of block time has passed without a gap; its counts keep following every
block. A topic that never lost a block has no such status.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from polywear_ros.core.bounds import MAX_CHANNEL_NAME_CHARS, MAX_CHANNELS
from polywear_ros.nodes.messages import stamp_s
from polywear_ros.programs.monitoring.block_gaps import BlockGap, BlockGapCounter

if TYPE_CHECKING:
    from polywear_ros.nodes.base import PolywearNode

__all__ = ["HOLD_S", "BlockLossReporter"]

#: Block time after the last gap for which the status stays WARN, s.
HOLD_S = 60.0
_WARN, _OK = 1, 0


class BlockLossReporter:
    """Counts lost blocks per topic and reports them (module docstring).

    Args:
        node: The node whose /diagnostics and log carry the reports.
        hold_s: Block time a WARN is held after the last gap, s.

    Attributes:
        counter: The counts.
    """

    def __init__(self, node: PolywearNode, *, hold_s: float = HOLD_S) -> None:
        self._node = node
        self.hold_s = hold_s
        self.counter = BlockGapCounter()
        self._reported: set[str] = set()

    def observe(self, topic: str, msg: Any) -> BlockGap | None:
        """Account for one received block (before it is checked: a rejected block is not lost).

        Args:
            topic: The topic's resolved name.
            msg: The ``AxleBoxAcceleration``.

        Returns:
            The gap before it, if any.
        """
        channels = msg.channels
        if len(channels) > MAX_CHANNELS or any(len(c) > MAX_CHANNEL_NAME_CHARS for c in channels):
            self.counter.ignored += 1  # rejected by the input checks (D43), not a stream
            return None
        key = tuple(channels)
        gap = self.counter.observe(
            topic, key, stamp_s(msg), int(msg.samples_per_channel), float(msg.sample_rate_hz)
        )
        state = self.counter.stream(topic, key)
        if state is None:
            return gap
        if gap is not None:
            self._node.get_logger().warning(
                f"{gap.blocks} block(s) lost on {gap.stream}: {gap.gap_s:.3f} s missing before "
                f"the block at {gap.at_s:.3f} s",
                throttle_duration_sec=5.0,
            )
            self._reported.add(topic)
        if topic in self._reported:  # once a topic lost a block, its counts follow every block
            held = state.last_stamp_s - state.last_gap_at_s > self.hold_s
            self._report(topic, _OK if held and gap is None else _WARN)
        return gap

    def _report(self, topic: str, level: int) -> None:
        received, lost, gaps = self.counter.totals(topic)
        streams = self.counter.of_topic(topic)
        last = max((s for s in streams if s.gaps), key=lambda s: s.last_gap_at_s, default=None)
        if last is None:
            return
        text = (
            f"{lost} block(s) lost in {gaps} gap(s) of {received + lost}; last: "
            f"{last.last_gap_blocks} block(s), {last.last_gap_s:.3f} s before the block at "
            f"{last.last_gap_at_s:.3f} s on {last.stream}"
        )
        if level == _OK:
            text = f"no block lost in the last {self.hold_s:g} s of blocks; {text}"
        self._node.health.update(
            f"blocks {topic}",
            level,
            text,
            received_blocks=received,
            lost_blocks=lost,
            gaps=gaps,
            last_gap_blocks=last.last_gap_blocks,
            last_gap_s=f"{last.last_gap_s:.6f}",
            last_gap_at_s=f"{last.last_gap_at_s:.6f}",
            last_block_stamp_s=f"{max(s.last_stamp_s for s in streams):.6f}",
            restarts=sum(s.restarts for s in streams),
            stream=last.stream,
        )
