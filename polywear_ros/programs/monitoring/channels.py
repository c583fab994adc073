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

from polywear_ros.core.bounds import MAX_AXLE_NUMBER, quote
from polywear_ros.core.errors import ConfigError, InputError

__all__ = [
    "ChannelMap",
    "ChannelSpec",
    "axle_partner",
    "channel_id_problem",
    "default_wheel_of_channel",
    "diagnostic_name",
    "parse_wheel_id",
    "wheel_id_problem",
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
    m = _CHANNEL_RE.fullmatch(channel)  # fullmatch: "$" would accept a trailing newline
    if m is None or channel_id_problem(channel) is not None:
        return None
    return f"{int(m.group(1))}{'L' if m.group(2) == 'left' else 'R'}"


def _axle_problem(digits: str) -> str | None:
    if len(digits) > 3 or digits.startswith("0") or not 1 <= int(digits) <= MAX_AXLE_NUMBER:
        return f"axle {quote(digits)} outside 1..{MAX_AXLE_NUMBER} (no leading zero)"
    return None


def channel_id_problem(channel: str) -> str | None:
    """Why a channel named ``axle<N>_<left|right>_z`` names no configured axle, or None.

    Args:
        channel: Channel name.

    Returns:
        The reason (an axle of 0, with a leading zero or above
        :data:`~polywear_ros.core.bounds.MAX_AXLE_NUMBER`), or None (a valid axle, or a name
        of another form: not a wheel channel at all).
    """
    m = _CHANNEL_RE.fullmatch(channel)
    return None if m is None else _axle_problem(m.group(1))


def wheel_id_problem(wheel_id: str, known: Sequence[str] = ()) -> str | None:
    """Why a wheel id is not one of the configured wheels, or None (D43).

    With ``known`` wheels (an explicit channel map, the configured wheel list) the id must be
    one of them; otherwise it must be ``<axle><L|R>`` with the axle in
    1..:data:`~polywear_ros.core.bounds.MAX_AXLE_NUMBER` (``''``, ``0R`` and a 20-digit axle
    are not wheels).

    Args:
        wheel_id: The id.
        known: The configured wheels (empty: the id pattern).

    Returns:
        The reason, or None.
    """
    if known:
        if wheel_id in known:
            return None
        return f"wheel id {quote(wheel_id)} is not a configured wheel ({', '.join(known)})"
    m = _WHEEL_RE.fullmatch(wheel_id) if isinstance(wheel_id, str) else None
    if m is None:
        return f"wheel id {quote(wheel_id)} is not <axle><L|R>"
    problem = _axle_problem(m.group(1))
    return None if problem is None else f"wheel id {quote(wheel_id)}: {problem}"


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

    def check_wheel(self, wheel_id: str) -> str:
        """A wheel id of this map (an explicit entry's wheel, else the id pattern; D43).

        Args:
            wheel_id: The id (e.g. an OorProfile's ``wheel_id``).

        Returns:
            The id.

        Raises:
            InputError: An id that is not a configured wheel (:func:`wheel_id_problem`).
        """
        problem = wheel_id_problem(wheel_id, self.wheel_ids())
        if problem is not None:
            raise InputError("wheel_id", quote(wheel_id), f"a configured wheel ({problem})")
        return wheel_id

    def wheel_ids(self) -> tuple[str, ...]:
        """Wheels of the explicit entries (empty with the naming rule)."""
        return tuple(dict.fromkeys(e.wheel_id for e in self.entries))
