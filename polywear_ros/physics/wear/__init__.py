"""Wear models of seed chapter 4: BRR, KTH, USFD and Zobory, global and local.

- :mod:`.models`: the regimes of Table 4-1 (unit slips corrected, see :mod:`.parameters`).
- :mod:`.coefficients`: equivalent coefficients K* and K# of Table 4-2.
- :mod:`.global_`: H = K* T gamma (Eq. 4-1), one depth per contact passage.
- :mod:`.local`: h(x, y) = K# tau xi (Eq. 4-2) on FASTSIM results, and the fused batch kernel.
"""

from polywear_ros.physics.wear.coefficients import equivalent_coefficient
from polywear_ros.physics.wear.global_ import global_wear_depth, global_wear_index
from polywear_ros.physics.wear.local import (
    local_wear_depth,
    local_wear_depth_batch,
    local_wear_distribution,
)
from polywear_ros.physics.wear.parameters import WearParameters, load_wear_config

__all__ = [
    "WearParameters",
    "equivalent_coefficient",
    "global_wear_depth",
    "global_wear_index",
    "load_wear_config",
    "local_wear_depth",
    "local_wear_depth_batch",
    "local_wear_distribution",
]
