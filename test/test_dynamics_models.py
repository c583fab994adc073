"""Dynamics: the model skeleton every model shares (base class, validation, parameter head)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.physics.dynamics import load_model, model_names, simulate
from polywear_ros.physics.dynamics.models import flexible_track, wheelset_cosleeper
from polywear_ros.physics.dynamics.parameters import (
    N_HEAD,
    P_CH,
    P_N0,
    P_V,
    ParameterSpec,
    flatten_parameters,
)
from polywear_ros.physics.dynamics.registry import DynamicsModel

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = {
    "wheelset_cosleeper": "wheelset_table3_1.yaml",
    "wheelset_flexible": "wheelset_flexible.yaml",
    "wheelset_flexible_track": "wheelset_flexible_track.yaml",
    "locomotive": "locomotive.yaml",
}
MODELS = {name: load_model(ROOT / "config" / file) for name, file in CONFIGS.items()}


def test_every_registered_model_has_a_config_here() -> None:
    assert set(model_names()) == set(CONFIGS)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_model_is_a_dynamics_model_with_the_shared_head(name: str) -> None:
    model = MODELS[name]
    assert isinstance(model, DynamicsModel)
    assert model.name == name
    p = model.parameter_vector(12.5)
    assert p.shape == (model.n_param,)
    assert model.n_param > N_HEAD
    assert p[P_V] == 12.5
    assert p[P_N0] == model.static_normal_force_n
    assert p[P_CH] == model.contact.hertz_constant
    # the kernels are the module's dispatchers, unbound (class attributes)
    assert model.run.py_func.__module__ == model.rhs.py_func.__module__


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_with_parameters_without_changes_rebuilds_the_same_model(name: str) -> None:
    model = MODELS[name]
    again = model.with_parameters()
    assert type(again) is type(model)
    assert again.n_state == model.n_state
    assert np.array_equal(again.parameter_vector(20.0, 100.0), model.parameter_vector(20.0, 100.0))


def test_with_parameters_reaches_options_and_modes() -> None:
    rigid = MODELS["wheelset_cosleeper"].with_parameters(options__longitudinal_dof=False)
    assert not rigid.longitudinal_dof
    assert rigid.with_parameters().longitudinal_dof is False  # the option is kept
    track = MODELS["wheelset_flexible_track"].with_parameters(track__kind="rigid")
    assert track.n_state == 2 * flexible_track.NQ_WHEELSET
    flexible = MODELS["wheelset_flexible"]
    first = flexible.modes[0]
    changed = flexible.with_parameters(**{f"flexible__modes__{first.name}__frequency_hz": 77.0})
    assert changed.modes[0].frequency_hz == 77.0
    assert changed.modes[1:] == flexible.modes[1:]


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_unknown_parameter_names_the_model(name: str) -> None:
    with pytest.raises(ConfigError, match=f"no such parameter of the {name} model"):
        MODELS[name].with_parameters(wheelset__colour_index=1.0)


def test_flexible_track_reuses_the_rigid_wheelsets_specs() -> None:
    shared = set(flexible_track.PARAMETER_SPECS) & set(wheelset_cosleeper.PARAMETER_SPECS)
    assert len(shared) == 28  # with the two optional imbalance keys (D60)
    for key in shared:  # the same objects, not copies
        assert flexible_track.PARAMETER_SPECS[key] is wheelset_cosleeper.PARAMETER_SPECS[key]


def test_parameter_spec_bounds() -> None:
    assert ParameterSpec("-", below=0.5).accepts(0.0)
    assert not ParameterSpec("-", below=0.5).accepts(0.5)
    assert not ParameterSpec("m", inclusive=False).accepts(0.0)
    assert not ParameterSpec("m", -np.inf, inclusive=False, nonzero=True).accepts(0.0)
    assert ParameterSpec("m", -np.inf, inclusive=False, nonzero=True).accepts(-0.3)
    assert not ParameterSpec("-", 2.0, integer=True).accepts(3.0)
    assert ParameterSpec("-", 2.0, integer=True).accepts(3)
    assert not ParameterSpec("m/s").accepts(np.inf)
    assert ParameterSpec("m/s", infinite=True).accepts(np.inf)
    assert not ParameterSpec("m/s", infinite=True).accepts(np.nan)
    assert flatten_parameters({"a": {"b": 1, "c": {"d": 2}}, "e": 3}) == {
        "a.b": 1,
        "a.c.d": 2,
        "e": 3,
    }


def test_flange_layout_is_declared() -> None:
    assert MODELS["locomotive"].flange_diag_base is not None
    for name in ("wheelset_cosleeper", "wheelset_flexible", "wheelset_flexible_track"):
        assert MODELS[name].flange_diag_base is None
    result = simulate(MODELS["wheelset_cosleeper"], 20.0, 0.5)
    assert all(c.flange_normal_force_n is None for c in result.contact.values())
    assert result.bodies == {}


def test_a_look_alike_is_not_a_model() -> None:
    class LookAlike:
        rhs = MODELS["wheelset_cosleeper"].rhs

        def parameter_vector(self, *args: object) -> None:
            return None

    with pytest.raises(InputError, match="model"):
        simulate(LookAlike(), 20.0, 1.0)  # type: ignore[arg-type]
