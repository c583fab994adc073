"""MonitorConfig and the ``monitor`` parameter schema: one set of names, one set of defaults."""

from __future__ import annotations

import dataclasses

import pytest

from polywear_ros.io.config import validate_parameters
from polywear_ros.io.schemas import MONITOR, OOR_ESTIMATOR
from polywear_ros.programs.monitoring.config import NODE_ONLY_PARAMETERS, MonitorConfig

# MonitorConfig fields that are not node parameters (set by the node that runs the pipeline)
_NOT_PARAMETERS = {"source"}


def _default(value: object) -> object:
    return tuple(value) if isinstance(value, list) else value


def test_every_schema_parameter_is_a_field_or_node_only() -> None:
    fields = {f.name for f in dataclasses.fields(MonitorConfig)}
    for spec in MONITOR:
        if spec.name in NODE_ONLY_PARAMETERS:
            assert spec.name not in fields, spec.name
        else:
            assert spec.name in fields, spec.name


def test_node_only_parameters_are_in_the_schema() -> None:
    names = {spec.name for spec in MONITOR}
    assert set(NODE_ONLY_PARAMETERS) <= names


@pytest.mark.parametrize("field", dataclasses.fields(MonitorConfig), ids=lambda f: f.name)
def test_every_field_is_a_parameter_with_the_schema_default(field: dataclasses.Field) -> None:
    specs = {spec.name: spec for spec in MONITOR}
    if field.name in _NOT_PARAMETERS:
        assert field.name not in specs
        return
    assert field.name in specs
    assert field.default == _default(specs[field.name].default)
    assert type(field.default) is type(_default(specs[field.name].default))


def test_validated_schema_defaults_give_the_default_config() -> None:
    params = validate_parameters(MONITOR, {}, "<defaults>")
    assert MonitorConfig.from_params(params) == MonitorConfig()


def test_oor_estimator_measured_mode_shares_the_monitor_defaults() -> None:
    params = validate_parameters(OOR_ESTIMATOR, {}, "<defaults>")
    config = MonitorConfig.from_params(params)
    for spec in OOR_ESTIMATOR:
        if spec.name in {f.name for f in dataclasses.fields(MonitorConfig)}:
            assert getattr(config, spec.name) == _default(spec.default), spec.name
