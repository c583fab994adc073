"""`polywear reproduce`: the short page, the seed's numbers per entry, the hooks, the CLI.

The page is built once with the short default (what CI runs). Each computed entry is checked
against the seed's number with a stated tolerance, or against the documented difference
(docs/decisions.md D53-D58), or against an independent computation.
"""

from __future__ import annotations

import json
import math
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.cli.main import main
from polywear_ros.core.errors import InputError
from polywear_ros.programs.reproduce import compute as cp
from polywear_ros.programs.reproduce.entries import ENTRIES
from polywear_ros.programs.reproduce.page import reproduce
from polywear_ros.programs.reproduce.registry import (
    SEED_TEXT,
    Entry,
    EntryResult,
    Outcome,
    Requirement,
    SeedValue,
    run_entries,
)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.stack: list[str] = []
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "img":
            self.images.append(str(a["src"]))
        if tag in ("link", "script") or (tag == "a" and "://" in str(a.get("href", ""))):
            self.links.append(tag)
        if tag not in ("img", "meta", "br", "hr", "link"):
            self.stack.append(tag)

    def handle_endtag(self, tag: str) -> None:
        assert self.stack, tag
        assert self.stack[-1] == tag, (tag, self.stack[-5:])
        self.stack.pop()


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, EntryResult]]:
    folder = tmp_path_factory.mktemp("reproduce")
    path, results = reproduce(folder, log=lambda _s: None)
    return path, {r.entry.name: r for r in results}


def _ours(page, entry: str, key: str) -> float:
    result = page[1][entry]
    assert result.outcome is not None, entry
    value = result.outcome.values[key]
    assert value is not None, (entry, key)
    return float(value)


def test_short_page_parses_every_row_has_a_number_or_a_reason(page) -> None:
    path, results = page
    assert set(results) == {e.name for e in ENTRIES}
    parser = _Page()
    parser.feed(path.read_text(encoding="utf-8"))
    parser.close()
    assert parser.stack == []  # every element closed in order
    assert parser.links == []  # self-contained: no external stylesheet, script or link
    assert parser.images
    for src in parser.images:
        png = path.parent / src
        assert "/" not in src, src
        assert png.is_file(), src
        assert png.read_bytes()[:8] == PNG_MAGIC, src
    rows = [row for r in results.values() for row in r.rows]
    assert len(rows) == sum(len(e.seed_values) for e in ENTRIES)
    incomplete = [(r.entry, r.quantity) for r in rows if not r.complete]
    assert incomplete == []
    assert sum(r.ours is not None for r in rows) >= 45  # the computed entries give numbers
    stored = json.loads((path.parent / "rows.json").read_text())
    assert len(stored) == len(rows)
    # an entry whose model is missing says which one, in every row
    for name in ("bogie_frame_116",):
        assert all(r.reason.startswith("not computed: needs ") for r in results[name].rows)
    # every entry with a seed figure has a figure on the page (the computed ones)
    for name in ("p2", "figure3_8", "tendency", "figure3_13_14", "effects_map", "table5_1"):
        assert results[name].outcome is not None
        assert results[name].outcome.figures, name


@pytest.mark.skipif(not SEED_TEXT.is_file(), reason="seed text not on this machine")
def test_every_quote_is_verbatim_on_its_line() -> None:
    lines = SEED_TEXT.read_text(encoding="utf-8").splitlines()
    for e in ENTRIES:
        for v in e.seed_values:
            assert v.quote in lines[v.line - 1], (e.name, v.key, v.line)


def test_static_and_p2(page) -> None:
    # Table 3-1: m g / 2 + preload by hand; patch within 5 % of Table 4-3 (assumed curvature)
    assert _ours(page, "table3_1_static", "n0") == pytest.approx(3562 * 9.81 / 2e3 + 105, 1e-3)
    assert _ours(page, "table3_1_static", "a") == pytest.approx(8.6, rel=0.05)
    assert _ours(page, "table3_1_static", "b") == pytest.approx(6.6, rel=0.05)
    # P2: the FRF peak is the independent 2-DOF eigenfrequency (2 %); the locomotive's is the
    # seed's "around 40 Hz" within 1 Hz
    model = cp.config_model("wheelset_table3_1.yaml")
    assert _ours(page, "p2", "p2_t31") == pytest.approx(cp.p2_two_dof_hz(model), rel=0.02)
    assert _ours(page, "p2", "p2_loco") == pytest.approx(40.0, abs=1.0)
    assert _ours(page, "p2", "p2_t61") == pytest.approx(27.8, abs=1.5)


def test_p2_hertz_sensitivity_reaches_eq_3_4() -> None:
    """D55: stiffer contact -> P2 rises monotonically to the rigid limit, Eq. 3-4's 59 Hz."""
    model = cp.config_model("wheelset_table3_1.yaml")
    q = model.parameters
    rigid = math.sqrt((2 * q["primary.kz_npm"] + q["ballast.kz_npm"]) / (3562 + 308)) / (
        2 * math.pi
    )
    assert cp.p2_two_dof_hz(model, math.inf) == pytest.approx(rigid, rel=1e-12)
    assert rigid == pytest.approx(59.0, rel=0.015)  # Eq. 3-4 neglects the primary springs
    f = [cp.p2_two_dof_hz(model, k) for k in (1.0, 10.0, 1e4)]
    assert f[0] < f[1] < f[2] < rigid
    assert f[2] == pytest.approx(rigid, rel=1e-3)
    assert 0.94 * 59.0 < f[0] < 0.97 * 59.0  # the documented 4-5 % below the seed
    with pytest.raises(InputError, match="hertz_factor"):
        cp.p2_two_dof_hz(model, 0.0)


def test_table_4_3_and_4_4(page) -> None:
    for key, seed in (
        ("k_usfd_local", 2.3e-16),
        ("d_usfd_global", 2.6e-9),
        ("k_brr_global", 6e-11),
    ):
        # the seed's two significant figures
        assert _ours(page, "table4_3", key) == pytest.approx(seed, rel=0.025)
    # Table 4-4, local group: with the regimes on, the documented 11 % below the seed (D58);
    # with the regimes off (mild, as Table 4-3) the seed's ratios within 1 %
    for key, seed in (("kth_l", 6.36), ("usfd_l", 7.58)):
        assert 0.86 * seed < _ours(page, "table4_4", f"mean_{key}") < 0.92 * seed  # -11 %
        assert _ours(page, "table4_4", f"fluct_{key}") == pytest.approx(
            _ours(page, "table4_4", f"mean_{key}"), rel=1e-6
        )
    from polywear_ros.programs.studies.effects import locomotive_model

    f = [70 / 3.6 * 10 / (2 * math.pi * 0.625)]
    mild = cp.dynamic_wear(locomotive_model(), 70 / 3.6, f, nx=51, regimes=False)
    ratio = {f"{r.combination[0]}_{r.combination[1][0]}": r.mean_m / mild[-1].mean_m for r in mild}
    assert ratio["kth_l"] == pytest.approx(6.36, rel=0.01)
    assert ratio["usfd_l"] == pytest.approx(7.58, rel=0.01)
    # within the global group: BRR / Zobory global = the seed's 11.04 / 1.60 within 1 %; across
    # the groups the documented difference (D58)
    brr = _ours(page, "table4_4", "mean_brr_g") / _ours(page, "table4_4", "mean_zobory_g")
    assert brr == pytest.approx(11.04 / 1.60, rel=0.01)
    assert 0.85 < _ours(page, "table4_4", "mean_zobory_g") / 1.60 < 1.0


def test_fra6_wear_lies_below_12_hz(page) -> None:
    """Seed Figure 4-7: 'the main energy' (more than half) of the FRA 6 wear below 12 Hz."""
    assert _ours(page, "figure4_7_fra6", "fra6_low") > 50.0
    assert page[1]["figure4_9_eight_wheels"].rows[0].reason.startswith("not computed: needs")


def test_dynamic_wear_kth_is_the_librarys_local_wear_frf() -> None:
    """Two implementations: FASTSIM per state (compute.dynamic_wear) and the batch kernel."""
    from polywear_ros.programs.prediction.studies import local_wear_frf

    model = cp.config_model("wheelset_table3_1.yaml")
    f = [30.0, 50.0]
    ours = cp.dynamic_wear(model, 70 / 3.6, f, "oor", wheel="1L", combinations=[("kth", "local")])
    lib = local_wear_frf(model, 70 / 3.6, f, "oor", wheel="1L").frf
    np.testing.assert_allclose(np.abs(ours[0].frf), np.abs(lib), rtol=0.05)


def test_predictor_entries(page) -> None:
    assert _ours(page, "table4_5", "dominant_sine") == 10  # seed Figure 4-10
    assert _ours(page, "figure6_10_12_straight", "c10") == 10  # seed Figure 6-10
    assert _ours(page, "figure6_10_12_straight", "white") == 6  # seed Figure 6-12 (a)
    assert _ours(page, "figure3_8", "most") == 11  # seed Figure 3-8
    # documented difference (D55): the growth boundary one order lower than the seed's 12/13
    assert _ours(page, "figure3_8", "last_growing") == 11
    assert _ours(page, "tendency", "f1") == pytest.approx(6.0, abs=0.5)
    assert _ours(page, "tendency", "f2") == pytest.approx(59.0, rel=0.06)  # D55
    assert _ours(page, "tendency", "dom120") == 6
    # Figure 3-13: the diminishing order stops at the rail's 20 dB (within 1 dB); the rail-alone
    # level is the documented 2-5 dB below the seed's 31.15 dB (D56)
    assert _ours(page, "figure3_13_14", "o13_final") == pytest.approx(20.0, abs=1.0)
    assert 26.0 < _ours(page, "figure3_13_14", "o13_alone") < 29.2
    assert _ours(page, "figure3_13_14", "o11_final") > _ours(page, "figure3_13_14", "o11_alone")


def test_effects_entry_is_the_documented_difference(page) -> None:
    """D53/D54: linear 200 kN threshold of order 8 within 5 % of 0.24 mm; 49 kN not 0.16."""
    assert _ours(page, "effects_map", "th8_max") == pytest.approx(0.24, rel=0.05)
    assert 0.2 < _ours(page, "effects_map", "th8_min") < 0.26
    assert _ours(page, "effects_map", "n_cross") == 4  # orders 7-10 (seed: order 8 only)


def test_order_growth_per_1000km_by_repeated_passes() -> None:
    h = complex(2e-4, -1e-4)
    circ = 3.927
    n = 1e6 / circ
    direct = 20 * math.log10(abs(1 - h)) * n
    assert cp.order_growth_db_per_1000km(h, circ) == pytest.approx(direct, rel=1e-9)
    assert cp.order_growth_db_per_1000km(complex(-1e-9, 0), circ) > 0  # -Re H: grows


def test_requirement_hook_runs_the_entry_once_the_model_exists() -> None:
    value = SeedValue("x", "a value", "-", 1.0, "1", 1, "quote")
    state = {"have": False}
    entry = Entry(
        name="hook",
        title="t",
        reference="r",
        seed_values=(value,),
        method="m",
        short="s",
        full="f",
        compute=lambda full: Outcome(values={"x": 2.0 if full else 1.5}),
        requires=(Requirement("model_x", "model x", lambda: state["have"]),),
    )
    (missing,) = run_entries([entry])
    assert missing.outcome is None
    assert missing.rows[0].reason == "not computed: needs model x (model_x)"
    state["have"] = True
    (done,) = run_entries([entry], full=True)
    assert done.rows[0].ours == 2.0
    assert done.rows[0].difference == pytest.approx(1.0)
    with pytest.raises(InputError, match="requires"):
        Entry("bad", "t", "r", (value,), "m", "s", "f", compute=None)


def test_cli_only_one_entry_and_bad_name(tmp_path: Path, capsys) -> None:
    assert main(["reproduce", "--only", "table4_3", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "1 entries, 12 rows, 12 with a number" in out
    assert (tmp_path / "index.html").is_file()
    assert main(["reproduce", "--only", "nonsense", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--only" in err
    assert "nonsense" in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_sleeper_passing_study_time_domain_against_the_linear_thresholds() -> None:
    """D54: the time-domain thresholds of order 8 with and without the sleeper passing.

    Without it they are the linear ones (2 %); with it both are lower (0.223 / 0.195 mm).
    """
    from polywear_ros.programs.reproduce.sensitivity import sleeper_passing_thresholds
    from polywear_ros.programs.studies.effects import locomotive_model

    study = sleeper_passing_thresholds()
    hi, lo, _ = cp.linear_runout_thresholds(locomotive_model(sleeper_passing=False), 70 / 3.6, [8])
    assert study[False][0] == pytest.approx(hi[0], rel=0.02)
    assert study[False][1] == pytest.approx(lo[0], rel=0.02)
    assert study[True][0] == pytest.approx(0.223e-3, abs=0.005e-3)
    assert study[True][1] == pytest.approx(0.195e-3, abs=0.005e-3)


def test_p1_on_a_rigid_track_is_the_wheelset_on_its_hertz_springs(page) -> None:
    """Figure 7-11 (rigid): P1 = sqrt((2 k_Hertz + 2 k_primary) / m_wheelset) / 2 pi by hand.

    The short version's 10 Hz grid: within 5 %. The seed's 189 Hz is a locomotive (D58).
    """
    import yaml

    from polywear_ros.core.paths import REPO_ROOT
    from polywear_ros.physics.contact.hertz import normal_stiffness

    doc = yaml.safe_load((REPO_ROOT / "config" / "wheelset_flexible_track.yaml").read_text())
    q = doc["/**"]["ros__parameters"]["dynamics"]
    m = q["wheelset"]["mass_kg"]
    n0 = m * 9.81 / 2 + q["primary"]["preload_n"]
    c = q["contact"]
    curv_b = 0.5 * (1 / c["rail_crown_radius_m"] + 1 / c["wheel_transverse_radius_m"])
    k_h = normal_stiffness(
        n0, 1 / (2 * q["wheelset"]["radius_m"]), curv_b, c["youngs_modulus_pa"], c["poisson_ratio"]
    )
    hand = math.sqrt((2 * k_h + 2 * q["primary"]["kz_npm"]) / m) / (2 * math.pi)
    assert _ours(page, "figure7_11_p1", "rigid") == pytest.approx(hand, rel=0.05)
    assert page[1]["figure7_11_p1"].rows[1].reason.startswith("short version")


def test_table_5_1_model_diminishes_order_19(page) -> None:
    """The documented difference: the field grows order 19, the model's tendency diminishes it."""
    rows = {r.quantity[:20]: r for r in page[1]["table5_1"].rows}
    assert all(r.seed_value is not None and r.seed_value > 0 for r in rows.values())
    assert _ours(page, "table5_1", "rate1") < 0
    assert page[1]["figure3_10"].rows[0].reason.startswith("short version")


def test_figure_6_12_curves_run_in_the_prediction_loop(page) -> None:
    """The curve rows compute (the operating-profile hook is true now): every row a number.

    The seed's statements are checked where ours must agree physically: the fastest order grows
    faster on every smaller radius (more creepage, more wear), and on R 300 m the contact is
    lost before the 10 iterations (39,270 km) end, as in the seed (27,475 km).
    """
    result = page[1]["figure6_12_curves"]
    assert result.outcome is not None
    assert all(r.ours is not None and math.isfinite(r.ours) for r in result.rows)
    assert all(not r.reason.startswith("not computed") for r in result.rows)
    assert result.outcome.texts["faster"].startswith("yes")
    assert _ours(page, "figure6_12_curves", "faster") > 10.0
    assert 0.0 < _ours(page, "figure6_12_curves", "r300_km") < 39_270.0
    for key in ("straight", "r1200", "r900", "r600", "r300"):
        assert 1 <= _ours(page, "figure6_12_curves", f"dom_{key}") <= 20
    assert result.outcome.figures
    assert result.outcome.tables


def test_curve_scenario_creepage_follows_the_curving_kinematics() -> None:
    """R 600 m with the 822 N m torque: the longitudinal creepages against kinematics.

    On a left-hand curve the outer (right) wheel has to roll 2 b0 / R further per metre than
    the inner one; the wheelset, held by the primary suspension, shifts outwards so that the
    rolling-radius difference takes part of it, never more: the creepage difference
    xi_R - xi_L lies between 0 and 2 b0 / R (= 2.5e-3). On straight track the traction torque
    gives xi_x < 0 on both wheels (MODELS.md), equal by symmetry, and the curve's creepage makes
    more wear on both wheels than the straight track's.
    """
    from polywear_ros.programs.prediction.operating import simulate_operating_wear
    from polywear_ros.programs.prediction.plans import TrackSpec, build_track
    from polywear_ros.programs.prediction.wear_run import WearSettings

    model = cp.config_model("wheelset_flexible.yaml")
    b0 = float(model.parameters["wheelset.contact_half_spacing_m"])
    v = 70.0 / 3.6
    distance = 2 * math.pi * 0.625 * 1.5
    runs = {}
    for radius in (None, 600.0):
        op = cp.curve_operating_profile(model, radius, distance + 20.0)
        runs[radius] = simulate_operating_wear(
            model,
            v,
            distance,
            build_track(TrackSpec(), distance + 20.0, 0),
            None,
            WearSettings(nx=12, ny=12),
            op,
            settling_s=0.3,
            output_rate_hz=2000.0,
        )
    straight, curve = runs[None], runs[600.0]
    xs = {w: float(np.mean(straight.creepage_longitudinal[w])) for w in ("1L", "1R")}
    assert xs["1L"] < 0.0
    assert xs["1R"] < 0.0
    assert xs["1L"] == pytest.approx(xs["1R"], rel=1e-6)
    xc = {w: float(np.mean(curve.creepage_longitudinal[w])) for w in ("1L", "1R")}
    share = (xc["1R"] - xc["1L"]) / (2 * b0 / 600.0)
    assert 0.0 < share <= 1.0
    for w in ("1L", "1R"):
        assert np.mean(curve.wear_m[w]) > 2.0 * np.mean(straight.wear_m[w])
