"""The condition store: wheel estimates and events in SQLite or PostgreSQL (docs D33)."""

from polywear_ros.io.store.schema import EVENT_KINDS
from polywear_ros.io.store.store import (
    DEFAULT_STORE_URL,
    ConditionStore,
    EstimateRecord,
    EventRecord,
    normalise_url,
    open_store,
)

__all__ = [
    "DEFAULT_STORE_URL",
    "EVENT_KINDS",
    "ConditionStore",
    "EstimateRecord",
    "EventRecord",
    "normalise_url",
    "open_store",
]
