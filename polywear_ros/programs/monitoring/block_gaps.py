"""Lost sample blocks, counted from the gaps in the blocks' own time line (D48).

An ``AxleBoxAcceleration`` block is stamped with the time of its first sample and holds
``samples_per_channel`` samples at ``sample_rate_hz``, so the next block of the same sensor
group is expected to start ``samples / rate`` later. A block that starts later than that by
more than half a block follows a gap; the gap is counted as ``round(gap / block duration)``
lost blocks (at least 1). A block that starts earlier by more than half a block (a replay
started again, a clock reset, a late block) is a restart of the time line: counted as such,
never as a loss.

What is counted is therefore exact for contiguous blocks of one length (what the suite's
publishers send), an estimate in blocks of the current length otherwise, and a lower bound
in one case: blocks lost after the last block received are seen only when a later block
arrives. Blocks are grouped into streams by topic and channel list (two sensor groups on one
topic are two time lines); at most ``max_streams`` are kept (the least recently seen is
dropped, with its counts added to the totals' ``forgotten`` fields).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

__all__ = ["BlockGap", "BlockGapCounter", "StreamGaps"]


@dataclass
class StreamGaps:
    """The time line of one stream of blocks.

    Attributes:
        topic: The topic.
        stream: ``<topic>``, or ``<topic> [<first channel> +<n-1>]`` for a second channel list
            on the same topic.
        next_start_s: Where the next block is expected to start, s.
        block_s: Duration of the last block, s.
        received: Blocks received.
        lost: Blocks counted as lost.
        gaps: Gaps seen.
        restarts: Blocks that started before the expected time by more than half a block.
        last_gap_blocks: Blocks lost in the last gap.
        last_gap_s: Missing time of the last gap, s.
        last_gap_at_s: Stamp of the block after the last gap, s (NaN: none yet).
        last_stamp_s: Stamp of the last block received, s.
    """

    topic: str
    stream: str
    next_start_s: float
    block_s: float
    received: int = 1
    lost: int = 0
    gaps: int = 0
    restarts: int = 0
    last_gap_blocks: int = 0
    last_gap_s: float = 0.0
    last_gap_at_s: float = math.nan
    last_stamp_s: float = math.nan


@dataclass(frozen=True)
class BlockGap:
    """A gap just seen.

    Attributes:
        stream: The stream (see :class:`StreamGaps`).
        blocks: Blocks counted as lost in it (>= 1).
        gap_s: Missing time, s.
        at_s: Stamp of the block after the gap, s.
    """

    stream: str
    blocks: int
    gap_s: float
    at_s: float


class BlockGapCounter:
    """Counts lost blocks per stream (module docstring).

    Args:
        max_streams: Most streams kept (>= 1).
    """

    def __init__(self, *, max_streams: int = 64) -> None:
        if max_streams < 1:
            raise ValueError(f"max_streams: got {max_streams}, expected >= 1")
        self.max_streams = max_streams
        self._streams: OrderedDict[tuple[str, tuple[str, ...]], StreamGaps] = OrderedDict()
        self.forgotten_received = 0
        self.forgotten_lost = 0
        self.ignored = 0

    def observe(
        self,
        topic: str,
        channels: tuple[str, ...],
        stamp_s: float,
        samples: int,
        rate_hz: float,
    ) -> BlockGap | None:
        """Account for one received block.

        Args:
            topic: The topic it came on.
            channels: Its channel names (the stream is the topic and this list).
            stamp_s: Its header stamp (first sample), s.
            samples: Samples per channel.
            rate_hz: Sample rate, Hz.

        Returns:
            The gap before this block, or None (contiguous, the first block, a restart, or a
            block whose stamp, length or rate is not finite and positive: ``ignored``, as its
            rejection is reported by the input checks).
        """
        if not (math.isfinite(stamp_s) and math.isfinite(rate_hz) and rate_hz > 0 and samples > 0):
            self.ignored += 1
            return None
        block_s = samples / rate_hz
        key = (topic, tuple(channels))
        state = self._streams.get(key)
        if state is None:
            self._add(key, stamp_s, block_s)
            return None
        self._streams.move_to_end(key)
        state.received += 1
        missing = stamp_s - state.next_start_s
        tolerance = 0.5 * state.block_s
        state.next_start_s = stamp_s + block_s
        state.last_stamp_s = stamp_s
        previous_block_s, state.block_s = state.block_s, block_s
        if missing < -tolerance:
            state.restarts += 1
            return None
        if missing <= tolerance:
            return None
        blocks = max(1, round(missing / previous_block_s))
        state.lost += blocks
        state.gaps += 1
        state.last_gap_blocks = blocks
        state.last_gap_s = missing
        state.last_gap_at_s = stamp_s
        return BlockGap(state.stream, blocks, missing, stamp_s)

    def _add(self, key: tuple[str, tuple[str, ...]], stamp_s: float, block_s: float) -> None:
        topic, channels = key
        label = topic
        if len(channels) and any(k[0] == topic and k[1] != channels for k in self._streams):
            label = f"{topic} [{channels[0]} +{len(channels) - 1}]"
        self._streams[key] = StreamGaps(
            topic, label, stamp_s + block_s, block_s, last_stamp_s=stamp_s
        )
        while len(self._streams) > self.max_streams:
            _, old = self._streams.popitem(last=False)
            self.forgotten_received += old.received
            self.forgotten_lost += old.lost

    def streams(self) -> list[StreamGaps]:
        """The streams kept, least recently seen first."""
        return list(self._streams.values())

    def stream(self, topic: str, channels: tuple[str, ...]) -> StreamGaps | None:
        """The stream of a topic and channel list, if kept."""
        return self._streams.get((topic, tuple(channels)))

    def of_topic(self, topic: str) -> list[StreamGaps]:
        """The kept streams of a topic."""
        return [s for s in self._streams.values() if s.topic == topic]

    def totals(self, topic: str) -> tuple[int, int, int]:
        """``(received, lost, gaps)`` of a topic's kept streams."""
        kept = self.of_topic(topic)
        return (
            sum(s.received for s in kept),
            sum(s.lost for s in kept),
            sum(s.gaps for s in kept),
        )
