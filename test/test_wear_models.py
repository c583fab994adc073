"""Wear models of seed Table 4-1: regimes, unit notes, boundaries, configuration."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.physics.wear.models import (
    brr_regime,
    brr_wear_rate,
    kth_regime,
    kth_wear_coefficient,
    usfd_regime,
    usfd_wear_rate,
    zobory_regime,
    zobory_wear_coefficient,
    zobory_wear_rate,
)
from polywear_ros.physics.wear.parameters import (
    WearMaterial,
    WearParameters,
    load_wear_config,
)

CONFIG = Path(__file__).resolve().parents[1] / "config" / "wear_models.yaml"
D = 1.25  # wheel diameter [m]; BRR's D cancels in the wear depth (Eq. 4-6)
H = 2.94e9
EPS = 1e-9


# ------------------------------------------------------------------------------- BRR


def test_brr_regimes_follow_table_4_1() -> None:
    assert brr_wear_rate(50.0, D) == pytest.approx(0.25e-12 * 50.0 / D)
    assert brr_wear_rate(150.0, D) == pytest.approx(25e-12 / D)
    assert brr_wear_rate(300.0, D) == pytest.approx((1.19 * 300.0 - 154.0) * 1e-12 / D)
    assert [brr_regime(t) for t in (99.9, 100.0, 200.0, 200.1)] == [
        "mild",
        "severe",
        "severe",
        "catastrophic",
    ]


def test_brr_continuous_at_100_n() -> None:
    below = brr_wear_rate(100.0 * (1 - EPS), D)
    at = brr_wear_rate(100.0, D)
    assert below == pytest.approx(at, rel=1e-8)


def test_brr_published_constants_jump_at_200_n() -> None:
    # 1.19*200 - 154 = 84, against the plateau 25: the published BRR function is discontinuous.
    at = brr_wear_rate(200.0, D) * D
    above = brr_wear_rate(200.0 * (1 + EPS), D) * D
    assert at == pytest.approx(25e-12)
    assert above == pytest.approx(84e-12, rel=1e-6)
    print(f"BRR at T gamma = 200 N: {at:.3e} -> {above:.3e} m^2 (x{above / at:.2f})")


# ------------------------------------------------------------------------------ USFD


def test_usfd_severe_constant_is_55e_minus_3_not_55e_minus_9() -> None:
    assert usfd_wear_rate(20e6) == pytest.approx(55.0e-3)
    mild_at_boundary = 5.3e-9 * 10.4e6
    assert mild_at_boundary == pytest.approx(55.0e-3, rel=3e-3)


def test_usfd_catastrophic_is_published_line_in_si() -> None:
    # 61.9*I - 4778.7 ug/(m mm^2), I in N/mm^2; 1 ug/(m mm^2) = 1e-3 kg/(m m^2).
    for i_nmm2 in (80.0, 100.0, 250.0):
        expected = (61.9 * i_nmm2 - 4778.7) * 1e-3
        assert usfd_wear_rate(i_nmm2 * 1e6) == pytest.approx(expected, rel=1e-12)
    assert usfd_regime(100e6) == "catastrophic"


def test_usfd_nearly_continuous_at_mild_severe_boundary() -> None:
    below = usfd_wear_rate(10.4e6 * (1 - EPS))
    at = usfd_wear_rate(10.4e6)
    jump = (below - at) / at
    print(f"USFD at 10.4 N/mm^2: mild {below:.5e}, severe {at:.5e} kg/(m m^2), {jump:+.2%}")
    assert abs(jump) < 3e-3  # 5.3*10.4 = 55.12 against the published 55.0 (3-digit rounding)
    assert [usfd_regime(x) for x in (10.39e6, 10.4e6, 77.2e6, 77.21e6)] == [
        "mild",
        "severe",
        "severe",
        "catastrophic",
    ]


def test_usfd_published_catastrophic_line_starts_at_zero() -> None:
    # 61.9 * 77.2 = 4778.68: the published catastrophic line crosses zero at the boundary, so the
    # wear rate drops from 55.0e-3 to 0 and regains 55.0e-3 only at 78.09 N/mm^2.
    at = usfd_wear_rate(77.2e6)
    above = usfd_wear_rate(77.2e6 * (1 + EPS))
    recover = (4778.7 + 55.0) / 61.9 * 1e6
    assert at == pytest.approx(55.0e-3)
    assert above == pytest.approx(0.0, abs=1e-4)
    assert usfd_wear_rate(recover) == pytest.approx(55.0e-3, rel=1e-9)
    print(f"USFD at 77.2 N/mm^2: {at:.3e} -> {above:.3e}; back to 55e-3 at {recover / 1e6:.2f}")


# ---------------------------------------------------------------------------- Zobory


def test_zobory_two_regimes() -> None:
    assert zobory_wear_coefficient(3.1e6) == 7e-10
    assert zobory_wear_coefficient(4e6) == 21e-10
    assert zobory_wear_rate(1e6) == pytest.approx(7e-10 * 1e6)
    assert zobory_regime(3.9e6) == "mild"
    assert zobory_regime(4.1e6) == "severe"
    # A step of the coefficient (x3) is what Table 4-1 defines: discontinuous by design.
    below = zobory_wear_rate(4e6 * (1 - EPS))
    above = zobory_wear_rate(4e6)
    assert above / below == pytest.approx(3.0, rel=1e-6)


def test_zobory_mild_without_regimes() -> None:
    assert zobory_wear_coefficient(1e9, regimes=False) == 7e-10


# ------------------------------------------------------------------------------- KTH


def test_kth_wear_map() -> None:
    p = WearParameters()
    assert kth_wear_coefficient(1e9, 0.1, H) == p.kth_k_mild
    assert kth_wear_coefficient(1e9, 0.9, H) == p.kth_k_mild
    assert kth_wear_coefficient(1e9, 0.2, H) == p.kth_k_severe
    assert kth_wear_coefficient(1e9, 0.7, H) == p.kth_k_severe
    assert kth_wear_coefficient(0.8 * H, 0.1, H) == p.kth_k_catastrophic
    assert kth_wear_coefficient(0.8 * H, 0.5, H) == p.kth_k_catastrophic
    assert kth_regime(1e9, 0.5, H) == "severe"
    assert kth_regime(2.5e9, 0.05, H) == "catastrophic"
    assert kth_regime(1e9, 0.05, H) == "mild"
    assert 30e-4 <= p.kth_k_severe <= 40e-4
    assert 300e-4 <= p.kth_k_catastrophic <= 400e-4


# ------------------------------------------------------------------------ properties


@settings(max_examples=300, deadline=None)
@given(st.floats(0.0, 1e12, allow_nan=False))
def test_wear_rates_never_negative(index: float) -> None:
    assert brr_wear_rate(index, D) >= 0.0
    assert usfd_wear_rate(index) >= 0.0
    assert zobory_wear_rate(index) >= 0.0


@settings(max_examples=200, deadline=None)
@given(st.floats(0.0, 1e9, allow_nan=False), st.floats(0.0, 1e9, allow_nan=False))
def test_usfd_monotone_within_regimes(x: float, y: float) -> None:
    lo, hi = min(x, y), max(x, y)
    if usfd_regime(lo) == usfd_regime(hi):
        assert usfd_wear_rate(lo) <= usfd_wear_rate(hi)


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, "x"])
def test_rates_reject_bad_index(bad: object) -> None:
    with pytest.raises(InputError, match="wear_index_pa"):
        usfd_wear_rate(bad)  # type: ignore[arg-type]


# ----------------------------------------------------------------------- configuration


def test_config_file_matches_code_defaults() -> None:
    cfg = load_wear_config(CONFIG)
    assert cfg.parameters == WearParameters()
    assert cfg.material == WearMaterial()
    assert cfg.material.longitudinal_elements == 51


def test_config_marks_assumptions() -> None:
    text = CONFIG.read_text(encoding="utf-8")
    for key in ("k_severe:", "k_catastrophic:", "e_boundary_wpm2:"):
        line = next(ln for ln in text.splitlines() if key in ln)
        assert "# assumption:" in line


def test_config_rejects_bad_value(tmp_path: Path) -> None:
    bad = tmp_path / "w.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    wear:\n      usfd:\n        i1_pa: -1.0\n")
    with pytest.raises(ConfigError, match=r"usfd\.i1_pa"):
        load_wear_config(bad)
    bad.write_text("/**:\n  ros__parameters:\n    wear:\n      usfd:\n        k_mld: 1.0\n")
    with pytest.raises(ConfigError, match="k_mld"):
        load_wear_config(bad)
    bad.write_text("/**:\n  ros__parameters:\n    wear:\n      usfd:\n        i1_pa: 10.4e6\n")
    with pytest.raises(ConfigError, match="finite number"):  # YAML 1.1 reads 10.4e6 as a string
        load_wear_config(bad)
    with pytest.raises(ConfigError, match="readable"):
        load_wear_config(tmp_path / "missing.yaml")
