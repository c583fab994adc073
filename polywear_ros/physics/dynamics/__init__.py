"""Vehicle-track dynamics (pure numpy/numba, no ROS): models, integrator, linearized FRF.

Models are registered by name (:mod:`polywear_ros.physics.dynamics.registry`); each has a module
with
its numba right-hand side and a parameter file in config/:

* ``wheelset_cosleeper`` (:mod:`polywear_ros.physics.dynamics.models.wheelset_cosleeper`): a rigid
  wheelset on
  a co-running sleeper, seed Tables 3-1 and 6-1.
* ``locomotive`` (:mod:`polywear_ros.physics.dynamics.models.locomotive`): carbody, two bogie
  frames, four
  wheelsets, four axle-hung motors, primary and secondary suspension, a co-running sleeper under
  every wheelset with the sleeper passing stiffness variation, seed 5.4.1 (config/locomotive.yaml).
* ``wheelset_flexible`` (:mod:`polywear_ros.physics.dynamics.models.flexible_wheelset`): the Table
  6-1 wheelset
  with the Table 6-2 flexible modes as modal coordinates (config/wheelset_flexible.yaml).
* ``wheelset_flexible_track`` (:mod:`polywear_ros.physics.dynamics.models.flexible_track`): the
  Table 6-1
  wheelset on beam rails over discrete sleepers, seed Table 7-1, a moving load
  (config/wheelset_flexible_track.yaml).

Shared pieces every model reuses: the base class
:class:`~polywear_ros.physics.dynamics.registry.DynamicsModel` (every model subclasses it; its
optional features, e.g. the flange-diagnostic layout, are declared there), the parameter
validation and the parameter vector's head of run and contact slots
(:mod:`~polywear_ros.physics.dynamics.parameters`), the RK4 loop inlined into each model's cached
run entry point (:mod:`~polywear_ros.physics.dynamics.integrator`), the excitation tables
(:mod:`~polywear_ros.physics.dynamics.tables`), the wheel-rail contact
(:mod:`~polywear_ros.physics.dynamics.wheel_rail`) and the equilibrium/linearization
(:mod:`~polywear_ros.physics.dynamics.linearize`).
"""

from polywear_ros.physics.dynamics.api import (
    FRF_OUTPUTS,
    AxleBoxAcceleration,
    BodyAcceleration,
    ContactLossWarning,
    SimulationResult,
    WheelContact,
    acceleration_torque_nm,
    frequency_response,
    load_model,
    simulate,
)
from polywear_ros.physics.dynamics.linearize import LinearSystem, linearize, static_equilibrium
from polywear_ros.physics.dynamics.models import flexible_track as _flexible_track  # registers
from polywear_ros.physics.dynamics.models import (
    flexible_wheelset as _flexible_wheelset,  # registers
)
from polywear_ros.physics.dynamics.models import locomotive as _locomotive  # registers
from polywear_ros.physics.dynamics.models import (
    wheelset_cosleeper as _wheelset_cosleeper,  # registers
)
from polywear_ros.physics.dynamics.profile import SpeedProfile
from polywear_ros.physics.dynamics.registry import Curve, model_names, register_model

__all__ = [
    "FRF_OUTPUTS",
    "AxleBoxAcceleration",
    "BodyAcceleration",
    "ContactLossWarning",
    "Curve",
    "LinearSystem",
    "SimulationResult",
    "SpeedProfile",
    "WheelContact",
    "acceleration_torque_nm",
    "frequency_response",
    "linearize",
    "load_model",
    "model_names",
    "register_model",
    "simulate",
    "static_equilibrium",
]

del _flexible_track, _flexible_wheelset, _locomotive, _wheelset_cosleeper
