"""Which acceleration channel belongs to which wheel: :class:`ChannelMap` and wheel ids.

Entries ``"axle2_left_z=2L"`` or ``"axle2_left_z=2L:0.62"`` (rolling radius in m) map a channel
to a wheel; with no entries a channel named ``axle<N>_<left|right>_z`` maps to wheel
``<N>L``/``<N>R`` with the nominal radius (other channels are ignored). Wheel ids are
``<axle><L|R>`` (:func:`parse_wheel_id`); the /diagnostics name of a wheel is
:func:`diagnostic_name`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from polywear_ros.core.errors import ConfigError

__all__ = [
    "ChannelMap",
    "ChannelSpec",
    "axle_partner",
    "default_wheel_of_channel",
    "diagnostic_name",
    "parse_wheel_id",
]

_CHANNEL_RE = re.compile(r"^axle(\d+)_(left|right)_z$")
_WHEEL_RE = re.compile(r"^(\d+)([LR])$")


@dataclass(frozen=True)
class ChannelSpec:
    """One acceleration channel of a wheel.

    Attributes:
        channel: Channel name in the blocks (``axle2_left_z``).
        wheel_id: Wheel (``2L``).
        radius_m: Rolling radius of the wheel, m.
    """

    channel: str
    wheel_id: str
    radius_m: float


def default_wheel_of_channel(channel: str) -> str | None:
    """Wheel id of a channel named ``axle<N>_<left|right>_z`` (``axle2_left_z`` -> ``2L``).

    Args:
        channel: Channel name.

    Returns:
        The wheel id, or None for any other name.
    """
    m = _CHANNEL_RE.match(channel)
    if m is None:
        return None
    return f"{int(m.group(1))}{'L' if m.group(2) == 'left' else 'R'}"


def diagnostic_name(wheel_id: str) -> str:
    """The /diagnostics status name of a wheel: ``2L`` -> ``polywear/axle2/left/oor``.

    Args:
        wheel_id: Wheel id (``<axle><L|R>``; other ids give ``polywear/<id>/oor``).

    Returns:
        The name.
    """
    parsed = parse_wheel_id(wheel_id)
    if parsed is None:
        return f"polywear/{wheel_id}/oor"
    axle, side = parsed
    return f"polywear/axle{axle}/{'left' if side == 'L' else 'right'}/oor"


def parse_wheel_id(wheel_id: str) -> tuple[int, str] | None:
    """Axle number and side of a wheel id ``<axle><L|R>`` (``2L`` -> ``(2, "L")``).

    Args:
        wheel_id: Wheel id.

    Returns:
        ``(axle, side)``, or None for an id of another form.
    """
    m = _WHEEL_RE.match(wheel_id)
    return None if m is None else (int(m.group(1)), m.group(2))


def axle_partner(wheel_id: str) -> str | None:
    """The other wheel of the same axle (``2L`` -> ``2R``), or None for another form of id."""
    parsed = parse_wheel_id(wheel_id)
    if parsed is None:
        return None
    axle, side = parsed
    return f"{axle}{'R' if side == 'L' else 'L'}"


@dataclass(frozen=True)
class ChannelMap:
    """Channel -> wheel and radius (module docstring).

    Attributes:
        entries: Explicit channels (empty: the ``axle<N>_<side>_z`` naming rule).
        nominal_radius_m: Radius of channels without their own, m.
    """

    entries: tuple[ChannelSpec, ...] = ()
    nominal_radius_m: float = 0.625

    @classmethod
    def parse(
        cls, items: Sequence[str], nominal_radius_m: float, source: str = "<ros parameters>"
    ) -> ChannelMap:
        """Parse ``"channel=wheel"`` or ``"channel=wheel:radius_m"`` entries.

        Args:
            items: The entries (parameter ``channel_map``).
            nominal_radius_m: Default radius, m.
            source: Named in errors.

        Returns:
            The map.

        Raises:
            ConfigError: A malformed entry, a bad radius or a channel given twice.
        """
        r0 = float(nominal_radius_m)
        out: list[ChannelSpec] = []
        seen: set[str] = set()
        for item in items:
            chan, sep, rest = str(item).partition("=")
            wheel, sep2, radius = rest.partition(":")
            chan, wheel = chan.strip(), wheel.strip()
            if not sep or not chan or not wheel:
                raise ConfigError(
                    source,
                    "channel_map",
                    item,
                    "entries 'channel=wheel' or 'channel=wheel:radius_m'",
                )
            r = r0
            if sep2:
                try:
                    r = float(radius)
                except ValueError:
                    r = math.nan
                if not (math.isfinite(r) and 0.1 <= r <= 2.0):
                    raise ConfigError(
                        source, "channel_map", item, "a radius in m between 0.1 and 2 after ':'"
                    )
            if chan in seen:
                raise ConfigError(source, "channel_map", item, "each channel once")
            seen.add(chan)
            out.append(ChannelSpec(chan, wheel, r))
        return cls(tuple(out), r0)

    def spec(self, channel: str) -> ChannelSpec | None:
        """The wheel of a channel, or None when the channel is not monitored."""
        if self.entries:
            return next((e for e in self.entries if e.channel == channel), None)
        wheel = default_wheel_of_channel(channel)
        return None if wheel is None else ChannelSpec(channel, wheel, self.nominal_radius_m)

    def wheel_ids(self) -> tuple[str, ...]:
        """Wheels of the explicit entries (empty with the naming rule)."""
        return tuple(dict.fromkeys(e.wheel_id for e in self.entries))
