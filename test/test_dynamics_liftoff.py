"""Dynamics: wheel lift-off (N = 0, never negative or NaN) with a warning; the run completes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from polywear_ros.physics.dynamics import ContactLossWarning, load_model, simulate
from polywear_ros.physics.oor.profile import runout, theta_grid

ROOT = Path(__file__).resolve().parents[1]


def test_two_mm_runout_order_8_at_120_kmh_lifts_off() -> None:
    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    profile = 1e-3 * np.sin(8 * theta_grid(4096))
    assert runout(profile) == pytest.approx(2e-3, rel=1e-3)
    speed = 120 / 3.6
    with pytest.warns(ContactLossWarning, match="contact lost"):
        result = simulate(model, speed, speed * 1.0, oor={"1L": profile, "1R": profile})
    assert result.contact_lost
    assert result.time_s[-1] == pytest.approx(1.0)
    for wid in ("1L", "1R"):
        c = result.contact[wid]
        assert np.all(np.isfinite(c.normal_force_n))
        assert np.all(c.normal_force_n >= 0.0)
        assert c.contact_lost.any()
        # intervals (runs of consecutive samples) without contact
        starts = np.flatnonzero(np.diff(c.contact_lost.astype(int)) == 1)
        assert starts.size >= 5
        for field in ("creepage_longitudinal", "semi_axis_a_m", "force_longitudinal_n"):
            assert np.all(np.isfinite(getattr(c, field)))
        assert np.all(c.semi_axis_a_m[c.contact_lost] == 0.0)
    assert np.all(np.isfinite(result.axlebox["1L"].vertical_mps2))
