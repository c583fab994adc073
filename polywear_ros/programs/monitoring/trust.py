"""Which external OOR may lower a wheel's level (issue 15 item 6, docs/decisions.md D50).

Pure: no ROS. The monitor's levels come from its own estimates (``estimate_in_monitor``) and
from OorProfiles on ``oor/estimated``. A profile from a *trusted* source (a publisher on the
monitor's ``trusted_oor_publishers`` allow-list, and no other publisher on the topic) is used as
it is. A profile from any other source may raise a wheel's level, never lower it below the
*trusted level*: the level of the wheel's last trusted evidence (the monitor's own estimate or a
trusted profile; at start the restored state). A profile that would lower it is ignored and
reported. Raising is let through because a false alarm is safe (a wheel is inspected), a masked
one is not.

The level a profile "would give" is its limit check's level
(:attr:`~polywear_ros.programs.monitoring.limits.LimitCheck.level`: ERROR at or above the limit,
WARN at or above ``warn_fraction`` of it, else OK), without the hysteresis: the hysteresis holds
a level, it never lowers one, so a profile whose raw level is at least the trusted level cannot
lower the wheel through the state machine either.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

__all__ = [
    "OorTrustDecision",
    "qualified_node_name",
    "untrusted_oor_decision",
    "untrusted_publishers",
]

_LEVEL_NAMES = ("OK", "WARN", "ERROR")


@dataclass(frozen=True)
class OorTrustDecision:
    """Whether an untrusted profile is used.

    Attributes:
        accepted: True: the profile is used (it raises or keeps the level).
        profile_level: The raw level the profile gives (0 OK, 1 WARN, 2 ERROR).
        trusted_level: The wheel's trusted level (None: no trusted evidence yet).
        reason: Why (for the log and /diagnostics).
    """

    accepted: bool
    profile_level: int
    trusted_level: int | None
    reason: str


def untrusted_oor_decision(
    wheel_id: str, profile_level: int, trusted_level: int | None
) -> OorTrustDecision:
    """The trust rule for a profile from an untrusted source (module docstring).

    Args:
        wheel_id: The wheel (for the reason).
        profile_level: The profile's limit-check level, 0..2.
        trusted_level: The wheel's trusted level, 0..2, None when there is none yet.

    Returns:
        Accepted when there is no trusted level or the profile's level is at least it.
    """
    p = int(profile_level)
    if trusted_level is None:
        return OorTrustDecision(True, p, None, f"wheel {wheel_id}: no trusted level yet")
    t = int(trusted_level)
    if p >= t:
        return OorTrustDecision(
            True, p, t, f"wheel {wheel_id}: {_LEVEL_NAMES[p]} is not below the trusted level"
        )
    return OorTrustDecision(
        False,
        p,
        t,
        f"wheel {wheel_id}: an untrusted profile ({_LEVEL_NAMES[p]}) may not lower the trusted "
        f"level {_LEVEL_NAMES[t]}; ignored",
    )


def qualified_node_name(name: str, namespace: str) -> str:
    """A node's fully qualified name, ``/<namespace>/<name>`` (``/name`` in the root)."""
    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    return f"{ns}/{name}"


def untrusted_publishers(
    publishers: Iterable[tuple[str, str]], allowed: Iterable[str], own_namespace: str = "/"
) -> list[str]:
    """The publishers (fully qualified node names) that are not on an allow-list.

    Args:
        publishers: ``(node_name, node_namespace)`` of every publisher on a topic (the graph's
            endpoint info; a node name only: it authenticates nothing, D50).
        allowed: Allowed node names: ``/ns/name`` fully qualified, or a bare ``name`` resolved
            in ``own_namespace``.
        own_namespace: The namespace bare names are resolved in (the monitor's).

    Returns:
        The sorted fully qualified names not allowed (duplicates once).
    """
    ok = {
        a if a.startswith("/") else qualified_node_name(a, own_namespace)
        for a in (str(x).strip() for x in allowed)
        if a
    }
    names = {qualified_node_name(n, ns) for n, ns in publishers}
    return sorted(names - ok)
