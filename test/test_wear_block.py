"""Block wear (no ROS): checked contact blocks, and their depths against per-sample references.

The references are the library's one-patch functions in a plain loop: local method,
``local_wear_depth(fastsim.solve(...))`` per sample; global method,
``global_wear_depth(..., fastsim.solve(...) forces ...)`` per sample; a lifted sample (N = 0) has
zero wear.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.contact import fastsim
from polywear_ros.physics.contact.kalker import creepage_coefficients
from polywear_ros.physics.wear.block import (
    BadBlockError,
    BlockWearOptions,
    block_kalker_coefficients,
    block_wear_depth,
    check_contact_block,
)
from polywear_ros.physics.wear.global_ import global_wear_depth
from polywear_ros.physics.wear.local import local_wear_depth

SPEED = 50 / 3.6  # m/s
MU, G, NU = 0.3, 8.0e10, 0.28
NX, NY = 20, 15


def _arrays(n: int, seed: int = 4) -> dict[str, np.ndarray]:
    """Seed Table 4-3's contact with fluctuations; every 7th sample lifted (N = 0, a = b = 0)."""
    rng = np.random.default_rng(seed)
    a = 0.0086 * (1 + 0.1 * rng.standard_normal(n))
    b = 0.0066 * (1 + 0.1 * rng.standard_normal(n))
    force = 122e3 * (1 + 0.3 * rng.standard_normal(n))
    force[::7] = 0.0
    a[::7] = 0.0
    b[::7] = 0.0
    return {
        "rolling_angle_rad": np.linspace(0.0, 1.0, n),
        "normal_force_n": force,
        "creepage_longitudinal": 1.5e-3 * (1 + rng.standard_normal(n)),
        "creepage_lateral": 0.5e-3 * (1 + rng.standard_normal(n)),
        "spin_1pm": 0.08 * (1 + 0.5 * rng.standard_normal(n)),
        "semi_axis_a_m": a,
        "semi_axis_b_m": b,
        "kalker_c11": np.zeros(0),
        "kalker_c22": np.zeros(0),
        "kalker_c23": np.zeros(0),
    }


def _options(model: str, method: str, **extra: Any) -> BlockWearOptions:
    return BlockWearOptions(
        model, method, friction=MU, shear_modulus_pa=G, poisson_ratio=NU, nx=NX, ny=NY, **extra
    )


def _patch(arrays: dict[str, np.ndarray], k: int) -> fastsim.FastsimResult:
    return fastsim.solve(
        arrays["semi_axis_a_m"][k],
        arrays["semi_axis_b_m"][k],
        arrays["normal_force_n"][k],
        arrays["creepage_longitudinal"][k],
        arrays["creepage_lateral"][k],
        arrays["spin_1pm"][k],
        MU,
        G,
        NU,
        NX,
        NY,
    )


@pytest.mark.parametrize(("model", "handling"), [("kth", "average"), ("usfd", "maximum")])
def test_local_block_equals_the_per_sample_reference(model: str, handling: str) -> None:
    arrays = _arrays(30)
    block = check_contact_block(SPEED, arrays)
    depth = block_wear_depth(block, _options(model, "local", handling=handling))
    expected = [
        local_wear_depth(_patch(arrays, k), model, SPEED, handling=handling) for k in range(30)
    ]
    np.testing.assert_allclose(depth, expected, rtol=1e-12, atol=0.0)
    lifted = arrays["normal_force_n"] == 0.0
    assert np.all(depth[lifted] == 0.0)
    assert np.all(depth[~lifted] > 0.0)


@pytest.mark.parametrize("model", ["brr", "usfd", "zobory"])
def test_global_block_equals_the_per_sample_reference(model: str) -> None:
    arrays = _arrays(30, seed=5)
    block = check_contact_block(SPEED, arrays)
    depth = block_wear_depth(block, _options(model, "global"))
    expected = []
    for k in range(30):
        patch = _patch(arrays, k)
        expected.append(
            global_wear_depth(
                model,
                patch.fx_n,
                patch.fy_n,
                patch.mz_nm,
                arrays["creepage_longitudinal"][k],
                arrays["creepage_lateral"][k],
                arrays["spin_1pm"][k],
                arrays["semi_axis_a_m"][k],
                arrays["semi_axis_b_m"][k],
                SPEED,
            )
            if arrays["normal_force_n"][k] > 0
            else 0.0
        )
    np.testing.assert_allclose(depth, expected, rtol=1e-12, atol=0.0)
    assert np.all(depth[arrays["normal_force_n"] > 0.0] > 0.0)


@pytest.mark.parametrize("method", ["local", "global"])
def test_the_blocks_own_kalker_coefficients_are_used(method: str) -> None:
    arrays = _arrays(21, seed=6)
    options = _options("usfd", method)
    without = block_wear_depth(check_contact_block(SPEED, arrays), options)
    loaded = arrays["normal_force_n"] > 0.0
    own = [np.ones(21), np.ones(21), np.ones(21)]
    for target, value in zip(
        own,
        creepage_coefficients(arrays["semi_axis_a_m"][loaded], arrays["semi_axis_b_m"][loaded], NU),
        strict=True,
    ):
        target[loaded] = value
    given = dict(arrays, kalker_c11=own[0], kalker_c22=own[1], kalker_c23=own[2])
    block = check_contact_block(SPEED, given)
    for got, value in zip(block_kalker_coefficients(block, NU), own, strict=True):
        np.testing.assert_array_equal(got, value)
    np.testing.assert_allclose(block_wear_depth(block, options), without, rtol=1e-12, atol=0.0)
    softer = dict(given, kalker_c11=0.5 * own[0])
    changed = block_wear_depth(check_contact_block(SPEED, softer), options)
    assert np.max(np.abs(changed - without)[loaded] / without[loaded]) > 1e-3


def test_empty_block_gives_no_depth() -> None:
    arrays = {name: np.zeros(0) for name in _arrays(1)}
    block = check_contact_block(SPEED, arrays)
    assert block.size == 0
    assert block.kalker is None
    assert block_wear_depth(block, _options("kth", "local")).shape == (0,)


@pytest.mark.parametrize(
    ("change", "field", "index"),
    [
        (lambda b: b.update(creepage_lateral=b["creepage_lateral"][:-1]), "creepage_lateral", 29),
        (lambda b: b["spin_1pm"].__setitem__(17, np.nan), "spin_1pm", 17),
        (lambda b: b["semi_axis_a_m"].__setitem__(12, np.inf), "semi_axis_a_m", 12),
        (lambda b: b["normal_force_n"].__setitem__(5, -10.0), "normal_force_n", 5),
        (lambda b: b["semi_axis_b_m"].__setitem__(9, 0.0), "semi_axis_b_m", 9),
        (lambda b: b.update(kalker_c11=np.ones(30)), "kalker_c22", 0),
    ],
)
def test_bad_block_names_the_field_and_the_first_bad_sample(
    change: Any, field: str, index: int
) -> None:
    arrays = _arrays(30)
    change(arrays)
    with pytest.raises(BadBlockError) as err:
        check_contact_block(SPEED, arrays)
    assert (err.value.field, err.value.index) == (field, index)
    assert f"{field}[{index}]" in str(err.value)


def test_the_earliest_bad_sample_is_named_and_the_speed_is_checked() -> None:
    arrays = _arrays(30)
    arrays["spin_1pm"][20] = np.nan
    arrays["creepage_longitudinal"][8] = np.inf
    with pytest.raises(BadBlockError) as err:
        check_contact_block(SPEED, arrays)
    assert (err.value.field, err.value.index) == ("creepage_longitudinal", 8)
    for speed in (0.0, np.nan):
        with pytest.raises(BadBlockError) as err:
            check_contact_block(speed, _arrays(30))
        assert (err.value.field, err.value.index) == ("speed_mps", None)
    lifted = {name: np.zeros(3) for name in _arrays(1)}
    assert check_contact_block(0.0, lifted).size == 3  # no load: any speed


def test_options_refuse_a_pair_the_seed_does_not_define() -> None:
    assert _options("KTH", "local").label == "kth/local"
    with pytest.raises(InputError, match="model"):
        _options("brr", "local")
    with pytest.raises(InputError, match="model"):
        _options("kth", "global")
    with pytest.raises(InputError, match="method"):
        _options("usfd", "both")
