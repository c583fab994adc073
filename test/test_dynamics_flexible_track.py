"""Dynamics: the wheelset on beam rails over discrete sleepers (seed 7.3-7.5, Table 7-1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import ConfigError
from polywear_ros.physics.dynamics import load_model, simulate
from polywear_ros.physics.dynamics.linearize import evaluate, linearize, static_equilibrium
from polywear_ros.physics.dynamics.models.flexible_track import (
    FlexibleTrack,
    rail_deflection,
    winkler_static_deflection_m,
)

ROOT = Path(__file__).resolve().parents[1]
# A 24 m section (40 bays) keeps the tests short; the shipped config has 60 m.
MODEL: FlexibleTrack = load_model(ROOT / "config" / "wheelset_flexible_track.yaml").with_parameters(
    track__bays=40, track__beam_start_m=-4.0
)
SPEED = 70 / 3.6
SPACING = 0.6


def _static(x0: float) -> tuple[float, float]:
    """(rail deflection under the left wheel, positive down, m; wheel load N) at x0."""
    p = MODEL.parameter_vector(SPEED, start_distance_m=x0)
    eq = static_equilibrium(MODEL, p)
    _, diag = evaluate(MODEL, p, eq)
    return -float(rail_deflection(MODEL, eq, x0)[0]), float(diag[0])


def test_static_deflection_matches_winkler() -> None:
    """Beam on discrete supports vs the continuous Winkler formula w0 = P beta / (2 k_f).

    Pad (120 MN/m) and ballast (150 MN/m) in series per rail seat, smeared over 0.6 m:
    k_f = 111 MN/m^2, beta = 1.41 1/m, w0 = 0.70 mm at 110 kN. beta a = 0.85 < 1, so the
    discrete support deviates from Winkler by a few per cent at most: tolerance 3 %.
    """
    x_start = MODEL.parameters["track.beam_start_m"]
    on_sleeper = x_start + 7 * SPACING
    mid_span = x_start + 7.5 * SPACING
    w_s, n_s = _static(on_sleeper)
    w_m, n_m = _static(mid_span)
    hand_s = winkler_static_deflection_m(MODEL, n_s)
    hand_m = winkler_static_deflection_m(MODEL, n_m)
    print(
        f"static rail deflection: over a sleeper {w_s * 1e3:.4f} mm, mid-span "
        f"{w_m * 1e3:.4f} mm; Winkler {hand_s * 1e3:.4f} / {hand_m * 1e3:.4f} mm "
        f"(N = {n_s:.0f} / {n_m:.0f} N)"
    )
    assert w_s == pytest.approx(hand_s, rel=0.03)
    assert w_m == pytest.approx(hand_m, rel=0.03)
    assert w_m > w_s  # softer between the sleepers: the source of the sleeper passing


def test_sleeper_passing_frequency_in_the_contact_force() -> None:
    """Perfect track, round wheels: the discrete supports alone excite N at V / a (seed 7.5)."""
    rate = 2000.0
    r = simulate(MODEL, SPEED, 14.0, output_rate_hz=rate)
    sel = r.time_s >= 0.1
    n = r.contact["1L"].normal_force_n[sel]
    spec = np.abs(np.fft.rfft((n - n.mean()) * np.hanning(n.size)))
    f = np.fft.rfftfreq(n.size, 1 / rate)
    band = (f > 5.0) & (f < 300.0)
    peak = float(f[band][np.argmax(spec[band])])
    expected = SPEED / SPACING
    print(
        f"normal-force spectrum peak {peak:.2f} Hz, V/a = {expected:.2f} Hz (bin {f[1]:.2f} Hz)"
        f"; N {n.min():.0f} .. {n.max():.0f} N"
    )
    assert abs(peak - expected) <= f[1]
    rigid = simulate(MODEL.with_parameters(track__kind="rigid"), SPEED, 14.0, output_rate_hz=rate)
    n_r = rigid.contact["1L"].normal_force_n
    assert np.ptp(n_r) < 1e-6 * n_r.mean()  # no sleepers, no passing excitation


def test_p2_mode_near_40_hz() -> None:
    """Seed 7.5: P2 around 40 Hz; from the eigen-analysis at the start position."""
    p = MODEL.parameter_vector(SPEED)
    system = linearize(MODEL, p, static_equilibrium(MODEL, p))
    ev = system.eigenfrequencies_hz()
    n = MODEL.nq
    # Eigenvalues and vectors from one call: eigvals() need not return the same order as eig().
    lam, vecs = np.linalg.eig(system.a)
    # The mode with the largest wheelset-bounce share among 20-80 Hz.
    z_row = list(system.state_indices).index(2)
    share = np.abs(vecs[z_row]) / np.linalg.norm(vecs[: n - 1], axis=0)
    cand = [
        (share[i], abs(lam[i]) / (2 * np.pi))
        for i in range(lam.size)
        if 20 < lam[i].imag / (2 * np.pi) < 80
    ]
    f_p2 = max(cand)[1]
    print(f"P2 (wheelset bounce on the track) {f_p2:.2f} Hz; {ev.size} eigenvalues")
    assert 35.0 <= f_p2 <= 45.0


def test_config_errors_are_named() -> None:
    with pytest.raises(ConfigError, match=r"track\.kind"):
        MODEL.with_parameters(track__kind="soft")
    with pytest.raises(ConfigError, match=r"track\.bays"):
        MODEL.with_parameters(track__bays=1.5)
    with pytest.raises(ConfigError, match=r"pad\.kz_npm"):
        MODEL.with_parameters(pad__kz_npm=-1.0)
