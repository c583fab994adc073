"""The shared input checks: converted values, and errors naming the input, value and expectation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import (
    finite_float,
    finite_vector,
    integer,
    nonnegative_float,
    positive_array,
    positive_float,
)


def _error(check, *args, **kwargs) -> InputError:
    with pytest.raises(InputError) as info:
        check(*args, **kwargs)
    return info.value


# -- integer ----------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [3, np.int64(3), np.uint8(3)])
def test_integer_accepts_python_and_numpy_integers(value) -> None:
    out = integer("count", value, minimum=1)
    assert out == 3
    assert type(out) is int


@pytest.mark.parametrize("value", [True, 3.0, "3", None, np.float64(3.0)])
def test_integer_rejects_other_types(value) -> None:
    err = _error(integer, "count", value, minimum=1)
    assert err.input_name == "count"
    assert err.value is value
    assert err.expected == "an integer >= 1"


def test_integer_bounds_are_inclusive_and_stated() -> None:
    assert integer("order", 1, minimum=1, maximum=5) == 1
    assert integer("order", 5, minimum=1, maximum=5) == 5
    low = _error(integer, "order", 0, minimum=1, maximum=5)
    high = _error(integer, "order", 6, minimum=1, maximum=5)
    assert (low.value, high.value) == (0, 6)
    assert low.expected == high.expected == "an integer >= 1 and <= 5"
    assert _error(integer, "n", 5, maximum=4).expected == "an integer <= 4"
    assert _error(integer, "n", 1.5).expected == "an integer"


def test_integer_keeps_a_given_expectation() -> None:
    err = _error(integer, "order", 0, "an integer OOR order >= 1", minimum=1)
    assert str(err) == "order: got 0, expected an integer OOR order >= 1"


# -- floats -----------------------------------------------------------------------------------


@pytest.mark.parametrize("check", [finite_float, positive_float, nonnegative_float])
def test_float_checks_reject_bools(check) -> None:
    err = _error(check, "speed_mps", True)
    assert (err.input_name, err.value) == ("speed_mps", True)


def test_nonnegative_float_accepts_zero_and_rejects_negatives_and_nan() -> None:
    assert nonnegative_float("k", 0) == 0.0
    assert _error(nonnegative_float, "k", -1e-12).expected == "a finite number >= 0"
    assert math.isnan(_error(nonnegative_float, "k", math.nan).value)


# -- finite_vector ----------------------------------------------------------------------------


def test_finite_vector_returns_float64_1d() -> None:
    out = finite_vector("radius_deviation_m", [0, 1, 2, 3], min_size=4)
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, [0.0, 1.0, 2.0, 3.0])


def test_finite_vector_names_the_first_non_finite_sample() -> None:
    err = _error(finite_vector, "time_s", [0.0, 1.0, math.inf, math.nan], "finite times (s)")
    assert err.input_name == "time_s"
    assert err.value == "non-finite value inf at index 2"
    assert err.expected == "finite times (s)"


def test_finite_vector_shape_and_size() -> None:
    flat = _error(finite_vector, "profile", np.zeros((2, 3)))
    assert (flat.value, flat.expected) == ("array of shape (2, 3)", "a 1-D array")
    short = _error(finite_vector, "profile", [1.0, 2.0], min_size=3)
    assert (short.value, short.expected) == ("2 samples", "at least 3 samples")
    text = _error(finite_vector, "profile", ["a", "b"])
    assert text.expected == "a 1-D array of real numbers"


# -- positive_array ---------------------------------------------------------------------------


def test_positive_array_keeps_the_shape() -> None:
    out = positive_array("order", [[1, 2], [3, 4]])
    assert out.shape == (2, 2)
    assert out.dtype == np.float64
    assert positive_array("order", 2.5).ndim == 0


def test_positive_array_shows_the_bad_values() -> None:
    err = _error(positive_array, "frequency_hz", [1.0, 0.0, -2.0, math.nan, 5.0, -1.0])
    assert err.input_name == "frequency_hz"
    assert err.value[:2] == [0.0, -2.0]
    assert math.isnan(err.value[2])
    assert len(err.value) == 3
    assert err.expected == "finite numbers > 0"


def test_positive_array_rejects_text() -> None:
    err = _error(positive_array, "a_m", "wide", "semi-axes > 0 (m)")
    assert (err.value, err.expected) == ("wide", "semi-axes > 0 (m)")
