"""WearSettings against the dynamics model: the friction and shear modulus it falls back to."""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

from polywear_ros.physics.dynamics import load_model
from polywear_ros.physics.wear.local import local_wear_depth_batch
from polywear_ros.programs.prediction.wear_run import WearSettings

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def model():
    return load_model(ROOT / "config" / "wheelset_table3_1.yaml")


def test_for_model_fills_friction_and_shear_modulus_from_the_model(model) -> None:
    resolved = WearSettings(nx=30).for_model(model)
    assert resolved.friction == float(model.parameters["contact.friction"])
    assert resolved.shear_modulus_pa == float(model.contact.shear_modulus_pa)
    assert resolved.nx == 30


def test_for_model_keeps_given_values(model) -> None:
    resolved = WearSettings(friction=0.21, shear_modulus_pa=7.5e10).for_model(model)
    assert (resolved.friction, resolved.shear_modulus_pa) == (0.21, 7.5e10)


def test_batch_options_are_keyword_options_of_the_batch(model) -> None:
    options = WearSettings(method=2, handling="maximum").batch_options(model)
    params = inspect.signature(local_wear_depth_batch).parameters
    assert set(options) <= {n for n, p in params.items() if p.kind is p.KEYWORD_ONLY}
    assert options["method"] == 2
    assert options["handling"] == "maximum"
    assert options["friction"] == float(model.parameters["contact.friction"])
