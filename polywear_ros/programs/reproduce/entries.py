"""The seed results of ``polywear reproduce`` (docs/decisions.md D57).

Every entry quotes the seed (``SEED_TEXT`` line and a verbatim excerpt), says how ours is
computed and what its short (CI) and full versions run. Entries whose model does not exist yet
name it (:class:`Requirement`): their rows carry that reason until the model is registered.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from polywear_ros.core.paths import REPO_ROOT
from polywear_ros.programs.reproduce import compute as cp
from polywear_ros.programs.reproduce import sensitivity as sens
from polywear_ros.programs.reproduce.registry import Entry, Figure, Outcome, Requirement, SeedValue

__all__ = ["ENTRIES", "entry_names"]

V70 = 70.0 / 3.6
V120 = 120.0 / 3.6
TABLE3 = "wheelset_table3_1.yaml"
TABLE6 = "wheelset_table6_1.yaml"
LOCO = "locomotive.yaml"
FLEX = "wheelset_flexible.yaml"


def _circ(model: Any) -> float:
    return 2 * math.pi * float(model.parameters["wheelset.radius_m"])


def _sv(  # noqa: PLR0917 - the SeedValue fields in order
    key: str, quantity: str, unit: str, value: float | None, text: str, line: int, quote: str
) -> SeedValue:
    return SeedValue(key, quantity, unit, value, text, line, quote)


# ------------------------------------------------------------------------------------------
# Table 3-1: static values
# ------------------------------------------------------------------------------------------


def _static(full: bool) -> Outcome:
    del full
    model = cp.config_model(TABLE3)
    n0 = float(model.static_normal_force_n)
    a, b = model.contact.patch(122e3)
    return Outcome(
        values={"n0": n0 / 1e3, "a": a * 1e3, "b": b * 1e3},
        notes=(
            (
                f"Static wheel load of the Table 3-1 model {n0 / 1e3:.2f} kN = 3562 kg x 9.81 / 2 "
                "+ 105 kN (the sleeper is below the contact). Contact semi-axes by Hertz at the "
                "Table 4-3 load of 122 kN with the assumed worn-tread curvature "
                "(config/wheelset_table3_1.yaml)."
            ),
        ),
    )


STATIC = Entry(
    name="table3_1_static",
    title="Table 3-1 wheelset: static wheel load and contact patch (Table 4-3 inputs)",
    reference="seed Table 3-1 (section 3.3) and Table 4-3 (section 4.3.1)",
    seed_values=(
        _sv("n0", "static wheel load (Table 4-3 N)", "kN", 122.0, "122 kN", 919, "122 [kN]"),
        _sv("a", "contact semi-axis a at 122 kN", "mm", 8.6, "0.0086 m", 923, "0.0086 [m]"),
        _sv("b", "contact semi-axis b at 122 kN", "mm", 6.6, "0.0066 m", 924, "0.0066 [m]"),
    ),
    method="load_model(config/wheelset_table3_1.yaml): static_normal_force_n, contact.patch(N).",
    short="as full (instant)",
    full="as short",
    compute=_static,
    reasons={
        "n0": "the seed's 122 kN is rounded; Table 3-1 gives 3562 kg and 105 kN (122.47 kN)",
        "a": "wheel transverse radius assumed (-1 m) to give the Table 4-3 patch (D5)",
        "b": "wheel transverse radius assumed (-1 m) to give the Table 4-3 patch (D5)",
    },
)


# ------------------------------------------------------------------------------------------
# P2 frequencies
# ------------------------------------------------------------------------------------------


def _p2(full: bool) -> Outcome:
    from polywear_ros.programs.studies.effects import locomotive_model, p2_mode  # noqa: PLC0415

    step = 0.01 if full else 0.05
    m3, m6 = cp.config_model(TABLE3), cp.config_model(TABLE6)
    f3, ff3, a3 = cp.frf_peak_hz(m3, 120 / 3.6, np.arange(40.0, 80.0, step))
    f6, ff6, a6 = cp.frf_peak_hz(m6, V70, np.arange(15.0, 45.0, step))
    loco = p2_mode(locomotive_model(), V70)
    study = sens.p2_hertz_sensitivity(m3)
    rows = tuple((f"{k:g}", f"{v:.2f}") for k, v in zip(study.factors, study.p2_hz, strict=True))

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        ax.semilogy(ff3, a3, label=f"Table 3-1 (peak {f3:.2f} Hz; seed 59 Hz)")
        ax.semilogy(ff6, a6, label=f"Table 6-1 (peak {f6:.2f} Hz; seed 27.8 Hz)")
        for f in (59.0, 27.8):
            ax.axvline(f, color="k", lw=0.6, ls="--")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("|N / z_rail| (N/m)")
        ax.legend()
        ax.set_title("Normal-force FRF to the vertical rail: the P2 peak")

    return Outcome(
        values={"p2_t31": f3, "p2_t61": f6, "p2_loco": loco.frequency_hz},
        notes=(
            (
                f"P2 of Table 3-1 by the 2-DOF hand model: {study.p2_hz[0]:.2f} Hz with the Hertz "
                f"springs, {study.rigid_hz:.2f} Hz with a rigid contact (seed Eq. 3-4, its 59 Hz); "
                f"the locomotive's P2 is the mode with most wheelset-z energy "
                f"({loco.frequency_hz:.2f} Hz, damping ratio {loco.damping_ratio:.3f})."
            ),
        ),
        figures=(Figure("p2_frf", "Normal-force FRF |N/z| (N/m) against frequency (Hz)", draw),),
        tables=(
            (
                "D55 sensitivity: P2 of Table 3-1 (2-DOF) against a factor on the Hertz stiffness",
                ("Hertz factor", "P2 Hz"),
                rows,
            ),
        ),
    )


P2 = Entry(
    name="p2",
    title="P2 frequencies: Table 3-1 wheelset, Table 6-1 wheelset, locomotive",
    reference="seed 3.3.3 Eq. 3-4 (Figure 3-6), 6.5.2 (Figure 6-12), 5.4.4 (Figure 5-22)",
    seed_values=(
        _sv("p2_t31", "P2, Table 3-1 wheelset", "Hz", 59.0, "59 Hz", 528, "5.4e8/(3562+308)"),
        _sv(
            "p2_t61",
            "P2, Table 6-1 wheelset",
            "Hz",
            27.8,
            "27.8 Hz",
            1674,
            "The frequency of this mode is 27.8 Hz",
        ),
        _sv(
            "p2_loco",
            "P2, locomotive",
            "Hz",
            40.0,
            "around 40 Hz",
            1422,
            "which is around 40 Hz in this case",
        ),
    ),
    method="Peak of |N / z_rail| of frequency_response (Table 3-1 at 120 km/h, Table 6-1 at "
    "70 km/h); the locomotive's P2 from effects.p2_mode (eigen-analysis).",
    short="FRF on a 0.05 Hz grid",
    full="FRF on a 0.01 Hz grid (seconds)",
    compute=_p2,
    reasons={
        "p2_t31": "D55: the seed's 59 Hz is Eq. 3-4 with a rigid contact; our Hertz springs in "
        "series lower it (sensitivity table)",
        "p2_t61": "D55: ballast damping zeta ~0.15 moves the |N| peak above the eigenfrequency",
        "p2_loco": "agrees (D9)",
    },
)


# ------------------------------------------------------------------------------------------
# Table 4-3
# ------------------------------------------------------------------------------------------

_T43 = {
    "N": 122e3,
    "gx": 1.5e-3,
    "gy": 0.5e-3,
    "phi": 0.08,
    "a": 0.0086,
    "b": 0.0066,
    "v": 50 / 3.6,
}
_T43_K = {
    ("brr", "global"): 6.0e-11,
    ("usfd", "global"): 6.5e-11,
    ("zobory", "global"): 8.6e-12,
    ("kth", "local"): 1.9e-16,
    ("usfd", "local"): 2.3e-16,
    ("zobory", "local"): 3.0e-17,
}
_T43_D = {
    ("brr", "global"): 2.4e-9,
    ("usfd", "global"): 2.6e-9,
    ("zobory", "global"): 3.4e-10,
    ("kth", "local"): 1.6e-9,
    ("usfd", "local"): 1.9e-9,
    ("zobory", "local"): 2.5e-10,
}


def _table43(full: bool) -> Outcome:
    from polywear_ros.physics.contact import fastsim  # noqa: PLC0415
    from polywear_ros.physics.wear.coefficients import equivalent_coefficient  # noqa: PLC0415
    from polywear_ros.physics.wear.global_ import global_wear_depth  # noqa: PLC0415
    from polywear_ros.physics.wear.local import local_wear_depth  # noqa: PLC0415

    del full
    t = _T43
    patch = fastsim.solve(
        t["a"], t["b"], t["N"], t["gx"], t["gy"], t["phi"], 0.3, 8.1e10, 0.3, nx=51, ny=51
    )
    values: dict[str, float | None] = {}
    for m, meth in _T43_K:
        values[f"k_{m}_{meth}"] = equivalent_coefficient(
            m, meth, t["a"], t["b"], 51, 0.3, 2.94e9, 7850.0
        )
        if meth == "global":
            d = global_wear_depth(
                m,
                patch.fx_n,
                patch.fy_n,
                patch.mz_nm,
                t["gx"],
                t["gy"],
                t["phi"],
                t["a"],
                t["b"],
                t["v"],
                7850.0,
                regimes=False,
            )
        else:
            d = local_wear_depth(patch, m, t["v"], 7850.0, 2.94e9, regimes=False)
        values[f"d_{m}_{meth}"] = d
    return Outcome(
        values=values,
        texts={k: f"{v:.3g}" for k, v in values.items() if v is not None},
        notes=(
            (
                "FASTSIM 51 x 51, G = 8.1e10 Pa, nu = 0.3 (not in Table 4-3: seed Table 7-1), "
                "mild coefficients (regimes off), as test/test_wear_table43.py."
            ),
        ),
    )


def _t43_values() -> tuple[SeedValue, ...]:
    out = []
    lines_k, lines_d = 929, 933
    for (m, meth), k in _T43_K.items():
        out.append(
            _sv(
                f"k_{m}_{meth}",
                f"equivalent coefficient {m} {meth}",
                "m/N" if meth == "global" else "m^3/N",
                k,
                f"{k:.1e}",
                lines_k,
                f"{k:.1e}",
            )
        )
    for (m, meth), d in _T43_D.items():
        out.append(
            _sv(
                f"d_{m}_{meth}",
                f"wear depth {m} {meth}",
                "m",
                d,
                f"{d:.1e}".replace("e-0", "e-"),
                lines_d,
                f"{d:.1e}".replace("e-0", "e-"),
            )
        )
    return tuple(out)


TABLE43 = Entry(
    name="table4_3",
    title="Table 4-3: equivalent wear coefficients and instantaneous wear depths",
    reference="seed Table 4-3 (section 4.3.1)",
    seed_values=_t43_values(),
    method="physics.wear.coefficients.equivalent_coefficient; FASTSIM (51 x 51) + "
    "global_wear_depth / local_wear_depth at the Table 4-3 inputs.",
    short="as full (under a second)",
    full="as short",
    compute=_table43,
    reasons={
        f"{p}_{m}_{meth}": "agrees to the seed's two significant figures "
        "(test/test_wear_table43.py)"
        for p in ("k", "d")
        for m, meth in _T43_K
    },
)


# ------------------------------------------------------------------------------------------
# Table 4-4 and 4-5: wear models in a dynamic run of the locomotive's 1L
# ------------------------------------------------------------------------------------------

_T44_MEAN = (11.04, 12.10, 1.60, 6.36, 7.58)
_T44_FLUCT = (10.60, 11.61, 1.53, 6.36, 7.58)
_T45_FINAL = (5.00, 5.10, 1.56, 5.79, 6.75)
_COMBO_KEYS = ("brr_g", "usfd_g", "zobory_g", "kth_l", "usfd_l")
_COMBO_NAMES = ("BRR", "USFD global", "Zobory global", "KTH", "USFD local")
#: Orders searched for the white-noise dominant order (f < 100 Hz at 70 km/h): with a flat
#: input per order the levels rise again towards P1 above order 30 (D58).
_WHITE_ORDERS = 20


def _table44(full: bool) -> Outcome:
    from polywear_ros.programs.studies.effects import locomotive_model  # noqa: PLC0415

    del full  # the linearized run is seed-scale (51 x 51 elements, the seed's m of Table 4-3)
    model = locomotive_model()
    f = V70 * 10 / _circ(model)  # C/10 at 70 km/h: 49.5 Hz (seed: "around 50 Hz")
    res = cp.dynamic_wear(model, V70, [f], "rail_vertical", nx=51)
    mild = cp.dynamic_wear(model, V70, [f], "rail_vertical", nx=51, regimes=False)
    values: dict[str, float | None] = {}
    for key, r in zip(_COMBO_KEYS, res[:-1], strict=True):
        values[f"mean_{key}"] = r.mean_m / res[-1].mean_m
        values[f"fluct_{key}"] = abs(r.frf[0]) / abs(res[-1].frf[0])
    rows = tuple(
        (
            f"{r.combination[0]} {r.combination[1]}",
            f"{r.mean_m:.3e}",
            f"{abs(r.frf[0]) * 1e-4:.3e}",
            f"{r.mean_m / res[-1].mean_m:.3f}",
            f"{m.mean_m / mild[-1].mean_m:.3f}",
        )
        for r, m in zip(res, mild, strict=True)
    )
    return Outcome(
        values=values,
        notes=(
            (
                f"Locomotive 1L, vertical rail C/10 at 70 km/h ({f:.1f} Hz), linearized about the "
                "static equilibrium, FASTSIM 51 x 51 (the seed's m), wear regimes on. The mean "
                "is the equilibrium wear (tangent track: spin only), the fluctuation |H| x 0.1 mm."
            ),
        ),
        tables=(
            (
                (
                    "Per model: mean wear per passage (m), fluctuation amplitude at 0.1 mm (m), "
                    "the mean ratio to Zobory local with the regimes on (as above) and off (D58)"
                ),
                ("model", "mean m", "fluctuation m", "ratio, regimes on", "ratio, regimes off"),
                rows,
            ),
        ),
    )


def _t44_values() -> tuple[SeedValue, ...]:
    out = []
    for key, name, mean, fl in zip(_COMBO_KEYS, _COMBO_NAMES, _T44_MEAN, _T44_FLUCT, strict=True):
        out.append(
            _sv(
                f"mean_{key}",
                f"mean ratio {name} / Zobory local",
                "-",
                mean,
                f"{mean:.2f}",
                963,
                f"{mean:.2f}",
            )
        )
        out.append(
            _sv(
                f"fluct_{key}",
                f"fluctuation ratio {name} / Zobory local",
                "-",
                fl,
                f"{fl:.2f}",
                964,
                f"{fl:.2f}",
            )
        )
    return tuple(out)


_T44_GLOBAL = (
    "D58: the reference Zobory local is raised by its severe regime at some elements; within "
    "the global group ours is the seed's (BRR / Zobory global 6.92 against 11.04 / 1.60 = 6.90)"
)
_T44_LOCAL = (
    "D58: with the wear regimes on, some of the 51 x 51 elements of the Zobory local patch are "
    "in its severe regime at the equilibrium; with the regimes off (mild, as the seed's Table "
    "4-3) the ratio is the seed's (the table on the page)"
)

TABLE44 = Entry(
    name="table4_4",
    title="Table 4-4: ratios of mean and fluctuation of the six wear models (dynamic run)",
    reference="seed Table 4-4, Figure 4-4 (section 4.3.1.1)",
    seed_values=_t44_values(),
    method="compute.dynamic_wear: the locomotive's 1L, rail C/10, 70 km/h; wear gradient of each "
    "model (FASTSIM + global/local wear) times the FRFs of N and the creepages.",
    short="FASTSIM 51 x 51, regimes on and off (seconds)",
    full="as short (the linearized run is seed-scale; no time-domain version yet)",
    compute=_table44,
    reasons={
        f"{p}_{k}": _T44_GLOBAL if k.endswith("_g") else _T44_LOCAL
        for p in ("mean", "fluct")
        for k in _COMBO_KEYS
    },
)


def _figure47(full: bool) -> Outcome:
    from polywear_ros.physics.excitation.spectra import psd_si  # noqa: PLC0415
    from polywear_ros.programs.studies.effects import locomotive_model  # noqa: PLC0415

    model = locomotive_model()
    # the random track's default band (TrackSpec.wavelength_band_m, 1-50 m): 0.39-19.4 Hz
    f = np.geomspace(V70 / 50.0, V70 / 1.0, 400 if full else 120)
    res = cp.dynamic_wear(model, V70, f, "rail_vertical", nx=50 if full else 30)
    s_z = psd_si("fra6", "vertical", f / V70) / V70  # m^2/Hz in time at 70 km/h
    low = f <= 12.0
    fractions = []
    spectra = {}
    for r in res:
        s_w = np.abs(r.frf) ** 2 * s_z
        fractions.append(float(np.trapezoid(s_w[low], f[low]) / np.trapezoid(s_w, f)))
        spectra[f"{r.combination[0]} {r.combination[1]}"] = s_w
    lowest = min(fractions)

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        for name, s_w in spectra.items():
            ax.loglog(f, s_w / s_w.max(), label=name)
        ax.axvline(12.0, color="k", ls="--", lw=0.7, label="12 Hz")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("wear PSD / its maximum (-)")
        ax.set_title("Locomotive 1L on vertical FRA 6, 70 km/h (linearized)")
        ax.legend(fontsize=7)

    return Outcome(
        values={"fra6_low": 100 * lowest},
        texts={"fra6_low": f"{100 * lowest:.1f} % (the lowest of the six models)"},
        notes=(
            (
                "PSD of the instantaneous wear |H_w|^2 S_FRA6 of each wear model (linearized "
                "dynamic_wear, the FRA 6 vertical PSD on both rails over the random track's "
                "default band 1-50 m, 0.39-19.4 Hz at 70 km/h); the share of its variance below "
                "12 Hz. Over 0.5-100 Hz the share is about 12 %: above the band the P2 peak of "
                "the wear FRF would dominate."
            ),
        ),
        figures=(Figure("figure4_7", "Normalized wear PSD against frequency (Hz)", draw),),
    )


FIGURE47 = Entry(
    name="figure4_7_fra6",
    title="Figure 4-7: the wear models under FRA 6 put the wear below 12 Hz",
    reference="seed Figure 4-7 (section 4.3.2.1)",
    seed_values=(
        _sv(
            "fra6_low",
            "share of the wear variance below 12 Hz (all models)",
            "%",
            None,
            "most (no number)",
            1011,
            "below 12 Hz at a speed of 70 km/h in this case",
        ),
    ),
    method="compute.dynamic_wear (locomotive 1L, rail_vertical) over the 1-50 m band times the "
    "FRA 6 vertical PSD.",
    short="120 frequencies, FASTSIM 30 x 30 (seconds)",
    full="400 frequencies, FASTSIM 50 x 50 (seconds)",
    compute=_figure47,
    reasons={
        "fra6_low": "the seed gives no number: 'the energy concentrated upon the lower "
        "frequencies is correctly reflected by all the wear models'; ours is the share"
    },
)

MEASURED8 = Entry(
    name="figure4_9_eight_wheels",
    title="Figures 4-8/4-9: the eight measured wheels of the locomotive",
    reference="seed Figures 4-8 and 4-9 (section 4.3.2.2)",
    seed_values=(
        _sv(
            "harmonics",
            "multiple frequency components at the rolling frequency",
            "Hz",
            5.0,
            "around 5 Hz",
            1024,
            "which is around 5 Hz in this case",
        ),
    ),
    method="the locomotive with the eight measured profiles of Figure 4-8, one per wheel.",
    short="-",
    full="-",
    compute=None,
    requires=(
        Requirement(
            "data/seed_figure4_8_oor.csv",
            "the eight measured profiles of seed Figure 4-8 (the project has one measured-like "
            "profile, data/measured_oor_example.csv)",
            (REPO_ROOT / "data" / "seed_figure4_8_oor.csv").is_file,
        ),
    ),
)


def _table45(full: bool) -> Outcome:
    from polywear_ros.programs.prediction.studies import predictor_with_track  # noqa: PLC0415
    from polywear_ros.programs.studies.effects import locomotive_model  # noqa: PLC0415

    model = locomotive_model()
    m = 40
    final = {}
    white = {}
    for wm in ("kth", "usfd", "zobory"):
        h_oor = cp.order_wear_frf(model, V70, m, "oor", wheel="1L", wear_model=wm)
        h_rail = cp.order_wear_frf(model, V70, m, "rail_vertical", wheel="1L", wear_model=wm)
        e = np.zeros(m, dtype=complex)
        e[9] = h_rail[9] * 0.1e-3
        res = predictor_with_track(np.zeros(4096), h_oor, e, 1e6, 10)
        final[wm] = res.order_level_db[-1]
        # equal-energy white noise: the same amplitude at every order (1 um), new each iteration
        res_w = predictor_with_track(np.zeros(4096), h_oor, h_rail * 1e-6, 1e6, 10)
        white[wm] = res_w.order_level_db[-1]
    ref = 10 ** (final["zobory"][9] / 20)
    values: dict[str, float | None] = {
        "final_kth_l": 10 ** (final["kth"][9] / 20) / ref,
        "final_usfd_l": 10 ** (final["usfd"][9] / 20) / ref,
        "dominant_sine": float(np.argmax(final["kth"]) + 1),
        "dominant_white": float(np.argmax(white["kth"][:_WHITE_ORDERS]) + 1),
    }
    orders = np.arange(1, m + 1)

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 2, 1)
        for wm, lv in final.items():
            ax.plot(orders, lv, marker=".", label=f"{wm} local")
        ax.set_xlabel("order")
        ax.set_ylabel("level after 10 iterations (dB re 1 um)")
        ax.set_title("rail C/10 0.1 mm (Figure 4-10)")
        ax.legend()
        ax2 = fig.add_subplot(1, 2, 2)
        for wm, lv in white.items():
            ax2.plot(orders, lv, marker=".", label=f"{wm} local")
        ax2.set_xlabel("order")
        ax2.set_title("flat rail input, 1 um per order (Figure 4-11)")
        ax2.legend()

    return Outcome(
        values=values,
        texts={k: f"{v:.0f}" for k, v in values.items() if k.startswith("dominant")},
        reasons={
            "final_brr_g": "global wear is not in the prediction loop (WearSettings.model: kth, "
            "usfd, zobory local only); the global methods' evolution is not computed",
            "final_usfd_g": "global wear is not in the prediction loop (local models only)",
            "final_zobory_g": "global wear is not in the prediction loop (local models only)",
        },
        notes=(
            (
                "Frequency-domain predictor (seed Figure 3-12, predictor_with_track) with the "
                "locomotive's 1L linearized local-wear FRFs at 70 km/h, 10 iterations, k = 1e6 "
                "(39,250 km); the full version is the same (the predictor is seed-scale)."
            ),
        ),
        figures=(Figure("table4_5_orders", "Order levels after 10 iterations (dB re 1 um)", draw),),
    )


TABLE45 = Entry(
    name="table4_5",
    title="Table 4-5, Figures 4-10/4-11: 10 iterations with rail C/10 0.1 mm and white noise",
    reference="seed Table 4-5, Figures 4-10 and 4-11 (section 4.3.3)",
    seed_values=(
        _sv(
            "final_brr_g",
            "final order-10 ratio BRR / Zobory local",
            "-",
            5.00,
            "5.00",
            1066,
            "5.00",
        ),
        _sv(
            "final_usfd_g",
            "final order-10 ratio USFD global / Zobory local",
            "-",
            5.10,
            "5.10",
            1066,
            "5.10",
        ),
        _sv(
            "final_zobory_g",
            "final order-10 ratio Zobory global / Zobory local",
            "-",
            1.56,
            "1.56",
            1066,
            "1.56",
        ),
        _sv(
            "final_kth_l",
            "final order-10 ratio KTH / Zobory local",
            "-",
            5.79,
            "5.79",
            1066,
            "5.79",
        ),
        _sv(
            "final_usfd_l",
            "final order-10 ratio USFD local / Zobory local",
            "-",
            6.75,
            "6.75",
            1066,
            "6.75",
        ),
        _sv(
            "dominant_sine",
            "dominant order, rail C/10 0.1 mm",
            "order",
            10.0,
            "10",
            1056,
            "exhibit the dominantly developed order of 10",
        ),
        _sv(
            "dominant_white",
            "dominant order, white noise",
            "order",
            6.0,
            "6",
            1074,
            "the 6th order should develop dominantly",
        ),
    ),
    method="predictor_with_track with the locomotive 1L's order FRFs (compute.order_wear_frf) "
    "per local wear model; rail C/10 0.1 mm, or a flat rail input (white noise).",
    short="as full (seconds)",
    full="as short: the predictor runs the seed's 10 iterations (39,250 km)",
    compute=_table45,
    reasons={
        "final_kth_l": "D58: order 10 (49.5 Hz) lies above our locomotive's P2 (39.8 Hz), a "
        "diminishing order: the OOR feedback caps the stronger wear models more (Figure 3-13's "
        "mechanism) and compresses the ratio more than in the seed (6.36 -> 5.79)",
        "final_usfd_l": "D58: as KTH (a diminishing order compresses the ratio)",
        "dominant_sine": "agrees",
        "dominant_white": "D55: the locomotive's P2 is 39.8 Hz (order 8 at 70 km/h); the seed's "
        "chapter 4 locomotive had its main resonance near 30 Hz (its own words)",
    },
)


# ------------------------------------------------------------------------------------------
# Figure 3-8 and the tendency curve
# ------------------------------------------------------------------------------------------


def _measured() -> Any:
    from polywear_ros.physics.oor.profile import load_oor_csv  # noqa: PLC0415

    return load_oor_csv(
        REPO_ROOT / "data" / "measured_oor_example.csv", spikes="remove", circumference_m=3.927
    )


def _figure38(full: bool) -> Outcome:
    model = cp.config_model(TABLE3)
    if full:
        from polywear_ros.programs.prediction.predict import predict  # noqa: PLC0415

        res = predict(REPO_ROOT / "config" / "predict_table3_1.yaml", progress=False)
        levels = np.asarray(res.order_level_db[:, 0])
        how = "time-domain loop (config/predict_table3_1.yaml: 10 iterations x 5 revolutions)"
    else:
        from polywear_ros.programs.prediction.evolution import (  # noqa: PLC0415
            frequency_domain_predictor,
        )

        h = cp.order_wear_frf(model, V70, 40)
        levels = frequency_domain_predictor(_measured(), h, 1e6, 10, 5).order_level_db
        how = "frequency-domain predictor (linearized KTH wear FRF), 10 iterations, k = 1e6"
    change = levels[-1] - levels[0]
    orders = np.arange(1, change.size + 1)
    grows = change > 0
    most = int(orders[int(np.argmax(change))])
    first = int(orders[(orders > most) & ~grows].min())  # the boundary above the most grown
    last = first - 1

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        ax.bar(orders, change, color=np.where(grows, "tab:red", "tab:blue"))
        ax.axvline(12.5, color="g", ls="--", label="seed boundary (12 grows, 13 diminishes)")
        ax.set_xlabel("order")
        ax.set_ylabel("level change after 10 iterations (dB)")
        ax.legend()

    return Outcome(
        values={
            "most": float(most),
            "last_growing": float(last),
            "first_diminishing": float(first),
        },
        texts={},
        notes=(f"Measured-like initial OOR (data/measured_oor_example.csv), 70 km/h, {how}.",),
        figures=(Figure("figure3_8", "Level change per order after 10 iterations (dB)", draw),),
    )


FIGURE38 = Entry(
    name="figure3_8",
    title="Figure 3-8: evolution of the measured OOR, 70 km/h, 10 iterations, k = 1e6",
    reference="seed Figure 3-8 (section 3.3.3)",
    seed_values=(
        _sv("most", "most grown order", "order", 11.0, "11", 552, "the 11th order is rather low"),
        _sv(
            "last_growing",
            "highest growing order below the boundary",
            "order",
            12.0,
            "12",
            552,
            "the orders of 12 and below grow",
        ),
        _sv(
            "first_diminishing",
            "lowest diminishing order above it",
            "order",
            13.0,
            "13",
            552,
            "those of 13 and above diminish",
        ),
    ),
    method="short: frequency_domain_predictor with order_frf (Table 3-1, KTH local); full: "
    "predict(config/predict_table3_1.yaml), the time-domain loop.",
    short="frequency-domain predictor (seconds)",
    full="time-domain loop, 10 iterations x 5 revolutions: 11 s measured (load 15-20)",
    compute=_figure38,
    reasons={
        "last_growing": "D55: our P2 is 56.5 Hz (Hertz in series) against the seed's 59 Hz: the "
        "boundary order is 11.4 instead of 12.2",
        "first_diminishing": "D55: boundary order 11.4 (P2 56.5 Hz) against 12.2",
        "most": "agrees",
    },
)


def _tendency(full: bool) -> Outcome:
    from polywear_ros.programs.prediction.studies import local_wear_frf, tendency  # noqa: PLC0415

    model = cp.config_model(TABLE3)
    if full:
        st = tendency(model, fmax_hz=500.0, with_rail=False, progress=False)
        how = "speed sweep (C/5, 10 um) to 500 Hz"
    else:
        frf = local_wear_frf(model, V70, np.arange(2.0, 500.5, 1.0))
        st = tendency(model, frf=frf, with_rail=False)
        how = "linearized wear FRF at 70 km/h, 2-500 Hz (1 Hz)"
    b = st.curve.boundary_frequencies_hz
    values: dict[str, float | None] = {
        "f1": float(b[0]) if b.size > 0 else None,
        "f2": float(b[1]) if b.size > 1 else None,
        "f3": float(b[2]) if b.size > 2 else None,
        "dom70": None if st.dominant_below_p2[0] is None else float(st.dominant_below_p2[0]),
        "dom120": None if st.dominant_below_p2[1] is None else float(st.dominant_below_p2[1]),
    }
    f = st.curve.frequencies_hz
    t = st.curve.tendency

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        ax.plot(f, t, label="ours")
        for x in (6.0, 59.0, 223.0):
            ax.axvline(x, color="k", ls="--", lw=0.7)
        ax.axhline(0, color="gray", lw=0.5)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("evolution tendency (normalized)")
        ax.set_title("Eq. 3-5 (dashed: the seed's 6, 59 and 223 Hz)")
        ax.legend()

    reasons = {"dom70": "agrees (the sweep)"} if full and values["dom70"] == 11.0 else {}
    return Outcome(
        values=values,
        reasons=reasons,
        notes=(f"Table 3-1 wheelset, KTH local wear, {how}.",),
        figures=(Figure("tendency", "Evolution tendency against frequency (Hz)", draw),),
    )


TENDENCY = Entry(
    name="tendency",
    title="Figures 3-6/3-7: the evolution tendency curve to 500 Hz",
    reference="seed Figures 3-6 and 3-7 (section 3.3.3)",
    seed_values=(
        _sv("f1", "lower boundary frequency", "Hz", 6.0, "6 Hz", 526, "is from 6 Hz to 59 Hz"),
        _sv("f2", "P2 boundary frequency", "Hz", 59.0, "59 Hz", 526, "is from 6 Hz to 59 Hz"),
        _sv("f3", "upper boundary frequency", "Hz", 223.0, "223 Hz", 526, "and above 223 Hz"),
        _sv(
            "dom70",
            "most dominant growing order, 70 km/h",
            "order",
            11.0,
            "11",
            541,
            "which is the 11th order at 70 km/h",
        ),
        _sv(
            "dom120",
            "most dominant growing order, 120 km/h",
            "order",
            6.0,
            "6",
            541,
            "the 6th order at 120 km/h",
        ),
    ),
    method="short: studies.tendency on local_wear_frf (linearized, 1 Hz grid); full: "
    "studies.tendency with the seed's speed sweep to 500 Hz.",
    short="linearized FRF (seconds)",
    full="speed sweep to 500 Hz: 45 s measured (load 15-20)",
    compute=_tendency,
    reasons={
        "f1": "agrees",
        "f2": "D55: Hertz springs in series (56.5 Hz)",
        "f3": "D58: the upper boundary is where the KTH wear's phase turns again; the seed "
        "says it does not know what sets it",
        "dom70": "D55: one order lower because the boundary is 11.4 (P2 56.5 Hz)",
        "dom120": "agrees",
    },
)


# ------------------------------------------------------------------------------------------
# Figures 3-13/3-14: a harmonic rail at a diminishing and at a growing order
# ------------------------------------------------------------------------------------------


def _figure313(full: bool) -> Outcome:
    model = cp.config_model(TABLE3)
    variants = None if full else dict(list(sens.TRACK_VARIANTS.items())[:4])
    study = sens.track_level_sensitivity(model, variants)
    base = study[0]
    rows = tuple(
        (
            s.label,
            f"{s.p2_hz:.1f}",
            f"{s.o13_track_alone_db:.2f}",
            f"{s.o13_final_db:.2f}",
            f"{s.o11_track_alone_db:.2f}",
            f"{s.o11_final_db:.2f}",
        )
        for s in study
    )

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        x = np.arange(len(study))
        for off, attr, name in (
            (-0.3, "o13_track_alone_db", "C/13 rail alone"),
            (-0.1, "o13_final_db", "C/13 final"),
            (0.1, "o11_track_alone_db", "C/11 rail alone"),
            (0.3, "o11_final_db", "C/11 final"),
        ):
            ax.bar(x + off, [getattr(s, attr) for s in study], width=0.2, label=name)
        for y in (31.15, 20.0, 31.5, 43.06):
            ax.axhline(y, color="k", lw=0.5, ls="--")
        ax.set_xticks(x, [s.label for s in study], rotation=20, ha="right", fontsize=7)
        ax.set_ylabel("level after 10 iterations (dB re 1 um)")
        ax.set_title("Figures 3-13/3-14 (dashed: the seed's 31.15, 20, 31.5, 43.06 dB)")
        ax.legend(fontsize=7)

    return Outcome(
        values={
            "o13_alone": base.o13_track_alone_db,
            "o13_final": base.o13_final_db,
            "o11_alone": base.o11_track_alone_db,
            "o11_final": base.o11_final_db,
        },
        notes=(
            (
                "Table 3-1 wheelset, vertical rail C/13 or C/11, 10 um, k = 1e6, 10 iterations "
                "at 70 km/h, frequency-domain predictor with the track contribution."
            ),
        ),
        figures=(
            Figure("figure3_13_14", "Order levels after 10 iterations per variant (dB)", draw),
        ),
        tables=(
            (
                "D56 sensitivity: levels after 10 iterations (dB re 1 um) per track variant",
                ("variant", "P2 Hz", "13 rail alone", "13 final", "11 rail alone", "11 final"),
                rows,
            ),
        ),
    )


FIGURE313 = Entry(
    name="figure3_13_14",
    title="Figures 3-13/3-14: harmonic rail C/13 and C/11, 10 um, k = 1e6, 10 iterations",
    reference="seed Figures 3-13 and 3-14 (section 3.3.6)",
    seed_values=(
        _sv(
            "o13_alone",
            "order 13, rail alone",
            "dB re 1 um",
            31.15,
            "31.15 dB",
            614,
            "would evolve to 31.15 dB",
        ),
        _sv(
            "o13_final",
            "order 13 with the OOR feedback (stops at the rail's level)",
            "dB re 1 um",
            20.0,
            "20 dB",
            616,
            "corresponding to the roughness of 20 dB",
        ),
        _sv(
            "o11_alone",
            "order 11, rail alone",
            "dB re 1 um",
            31.5,
            "31.5 dB",
            623,
            "accelerated from 31.5 dB to 43.06 dB",
        ),
        _sv(
            "o11_final",
            "order 11 with the OOR feedback",
            "dB re 1 um",
            43.06,
            "43.06 dB",
            623,
            "accelerated from 31.5 dB to 43.06 dB",
        ),
    ),
    method="sensitivity.track_level_sensitivity: predictor_with_track with order_frf of the "
    "Table 3-1 model (OOR and rail), per track variant.",
    short="the configured model and three variants (seconds)",
    full="six variants (seconds)",
    compute=_figure313,
    reasons={
        "o13_alone": "D56: order 13 (64.4 Hz) lies above our 56.5 Hz P2 (the seed's 59 Hz): "
        "our rail wear FRF there is smaller",
        "o13_final": "agrees (the OOR stops at the rail's 20 dB)",
        "o11_alone": "D56: order 11 (54.5 Hz) lies just below our P2",
        "o11_final": "D56: the feedback grows order 11 less: our order 11 is nearer the "
        "growth boundary (11.4, D55) than the seed's (12.2)",
    },
)


# ------------------------------------------------------------------------------------------
# Effects map (seed 5.4.4, Figure 5-22)
# ------------------------------------------------------------------------------------------


def _effects(full: bool) -> Outcome:
    orders = tuple(range(1, 41))  # seed Figure 5-22: orders 1-40, run-out 0-0.6 mm
    study = sens.effects_sensitivity(orders)
    base = study[0]
    j8 = orders.index(8)
    values: dict[str, float | None] = {
        "th8_max": float(base.max_force_m[j8] * 1e3),
        "th8_min": float(base.min_force_m[j8] * 1e3),
        "n_cross": float(len(base.crossing_orders())),
    }
    how = "linearized FRF, no sleeper passing"
    if full:
        from polywear_ros.programs.studies.effects import (  # noqa: PLC0415
            effects_map,
            runout_thresholds,
        )

        emap = effects_map(orders, list(np.arange(0.0, 0.61e-3, 0.05e-3)), [V70], progress=False)
        th = runout_thresholds(emap)
        values["th8_max"] = float(th.max_force_m[0, j8] * 1e3)
        values["th8_min"] = float(th.min_force_m[0, j8] * 1e3)
        lim = th.runout_limit_m[0]
        values["n_cross"] = float(np.sum(np.isfinite(lim) & (lim <= 0.6e-3)))
        how = "time-domain effects map (effects_map, sleeper passing, default settings)"
        sp = sens.sleeper_passing_thresholds()
        extra: tuple[tuple[Any, ...], ...] = tuple(
            ("with" if k else "without", f"{v[0] * 1e3:.3f}", f"{v[1] * 1e3:.3f}")
            for k, v in sp.items()
        )
    else:
        extra = ()
    rows = tuple(
        (
            v.label,
            f"{v.p2_hz:.2f}",
            f"{v.p2_damping:.3f}",
            " ".join(f"{r * 1e3:.3f}" for r in v.min_force_m[5:11]),
            " ".join(f"{r * 1e3:.3f}" for r in v.max_force_m[5:11]),
            ", ".join(str(o) for o in v.crossing_orders()) or "none",
        )
        for v in study
    )
    crossing = ", ".join(str(o) for o in base.crossing_orders())

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        for v in study[:4]:
            ax.semilogy(
                orders, np.minimum(v.max_force_m, v.min_force_m) * 1e3, marker="o", label=v.label
            )
        ax.axhline(0.6, color="gray", ls=":", label="0.6 mm")
        ax.plot([8, 8], [0.16, 0.24], "k*", ms=10, label="seed order 8: 0.16 / 0.24 mm")
        ax.set_xlabel("OOR order (70 km/h)")
        ax.set_ylabel("run-out at the first force limit (mm)")
        ax.set_title("Linearized run-out thresholds (200 kN / 49 kN)")
        ax.legend(fontsize=7)

    header = (
        "variant",
        "P2 Hz",
        "P2 zeta",
        "49 kN: orders 6..11",
        "200 kN: orders 6..11",
        "orders <= 0.6 mm",
    )
    tables: list[tuple[str, tuple[str, ...], tuple[tuple[Any, ...], ...]]] = [
        (
            (
                "D53/D54 sensitivity (linearized, orders 6-11): run-out (mm) at 49 kN and at "
                "200 kN, and the orders crossing a limit within 0.6 mm"
            ),
            header,
            rows,
        )
    ]
    if extra:
        tables.append(
            (
                (
                    "D54 sensitivity (time domain, order 8): run-out (mm) at 200 kN and at "
                    "49 kN with and without the sleeper passing"
                ),
                ("sleeper passing", "200 kN mm", "49 kN mm"),
                extra,
            )
        )

    return Outcome(
        values=values,
        texts={
            "n_cross": f"{values['n_cross']:.0f} (orders {crossing})"
            if not full
            else f"{values['n_cross']:.0f}"
        },
        notes=(
            (
                f"Locomotive, harmonic OOR on all eight wheels, orders 1-40, 70 km/h, {how}. "
                "The linear threshold of order 8 is 2 (N0 - 49 kN) / |H_N|; the time-domain "
                "map adds the sleeper passing (about +-9 kN at 32.4 Hz with the assumed "
                "eps = 0.05, D9), which lowers the 49 kN threshold from 0.231 to about "
                "0.197 mm (D54); the contact non-linearity changes the force by under 1 kN "
                "at 0.2 mm."
            ),
        ),
        figures=(Figure("effects_thresholds", "Run-out thresholds per order (mm)", draw),),
        tables=tuple(tables),
    )


EFFECTS = Entry(
    name="effects_map",
    title="Effects map at 70 km/h (Figure 5-22): run-out thresholds of the vertical force",
    reference="seed 5.4.4, Figure 5-22",
    seed_values=(
        _sv(
            "th8_max",
            "order 8: run-out reaching 200 kN",
            "mm",
            0.24,
            "0.24 mm",
            1422,
            "greater than 0.24 mm the maximum vertical force",
        ),
        _sv(
            "th8_min",
            "order 8: run-out reaching 49 kN",
            "mm",
            0.16,
            "0.16 mm",
            1422,
            "bigger than 0.16, the minimum vertical force",
        ),
        _sv(
            "n_cross",
            "orders crossing a limit within the map",
            "orders",
            1.0,
            "1 (order 8 only)",
            1422,
            "For all OOR orders, except the 8th order",
        ),
    ),
    method="short: compute.linear_runout_thresholds (normal-force FRF to the OOR, all wheels) "
    "and the sensitivity variants; full: effects_map (time domain) + runout_thresholds.",
    short="linearized (seconds after the first linearization)",
    full=(
        "time-domain map, 40 orders x 13 run-outs (0-0.6 mm, 520 locomotive runs) on 2 Dask "
        "workers, and the order-8 sleeper-passing study (6 runs): about 2-4 min (the effects "
        "bench: 206-293 runs per minute)"
    ),
    compute=_effects,
    reasons={
        "th8_max": "D54: agrees within 0.01 mm without the sleeper passing; with it (time "
        "domain) 0.22 mm",
        "th8_min": "D54: our swing is symmetric about 122 kN; the seed's pair 0.24 / 0.16 mm is "
        "symmetric only about 109 kN; the assumed sleeper passing gives our 0.197 mm",
        "n_cross": "D53: our P2 (39.99 Hz, zeta 0.094) passes 49-73 % of order 8's force per "
        "mm to orders 7, 9, 10; no damping in the sensitivity run leaves order 8 alone",
    },
)


# ------------------------------------------------------------------------------------------
# Table 5-1: the field's order 19 against the model's tendency
# ------------------------------------------------------------------------------------------


def _table51(full: bool) -> Outcome:
    from polywear_ros.programs.fleet.example import read_example  # noqa: PLC0415
    from polywear_ros.programs.studies.effects import locomotive_model  # noqa: PLC0415

    del full
    doc = read_example()
    model = locomotive_model()
    circ = _circ(model)
    f19 = V70 * 19 / circ
    h = cp.order_wear_frf(model, V70, 19, "oor", wheel="1L")[18]
    rate = cp.order_growth_db_per_1000km(h, circ)
    start = float(doc["reprofilings"][0]["level_db"])
    meas = [(m["odometer_km"] - 104800.0, float(m["level_db"])) for m in doc["measurements"][1:]]
    field_rate = (meas[0][1] - start) / meas[0][0] * 1000
    late_rate = (meas[1][1] - meas[0][1]) / (meas[1][0] - meas[0][0]) * 1000

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        x = [0.0] + [m[0] for m in meas]
        ax.plot(x, [start] + [m[1] for m in meas], "ko-", label="seed Table 5-1 (field, order 19)")
        xs = np.linspace(0, 50000, 20)
        ax.plot(
            xs, start + rate * xs / 1000, label=f"model, linear tendency ({rate:+.2f} dB/1000 km)"
        )
        ax.set_xlabel("km after the re-profiling")
        ax.set_ylabel("order-19 level (dB re 1 um)")
        ax.legend()

    return Outcome(
        values={"rate1": rate, "rate2": rate},
        texts={"rate1": f"{rate:+.3f} (model)", "rate2": f"{rate:+.3f} (model)"},
        notes=(
            (
                f"Field: {start:.1f} -> {meas[0][1]:.2f} dB in {meas[0][0]:.0f} km "
                f"({field_rate:.3f} dB/1000 km), then {late_rate:.3f} dB/1000 km "
                f"(data/table5_1_history.yaml). Model: the locomotive's 1L linearized KTH wear FRF "
                f"at order 19 ({f19:.1f} Hz, 70 km/h), 20 log10|1 - H| per passage x 1e6 m / C."
            ),
        ),
        figures=(Figure("table5_1", "Order-19 level against distance (dB re 1 um, km)", draw),),
    )


TABLE51 = Entry(
    name="table5_1",
    title="Table 5-1: the field's order 19 grows; the model's tendency at 70 km/h",
    reference="seed 5.3, Table 5-1, text under Figures 5-9/5-10",
    seed_values=(
        _sv(
            "rate1",
            "order-19 growth, 0-27,400 km (12 -> 18.96 dB)",
            "dB/1000 km",
            (18.96 - 12.0) / 27.4,
            "0.254",
            1254,
            "reached 18.96 dB after only 27,400 km",
        ),
        _sv(
            "rate2",
            "order-19 growth, 27,400-49,800 km (-> 22.74 dB)",
            "dB/1000 km",
            (22.74 - 18.96) / 22.4,
            "0.169",
            1254,
            "22.74 dB after only 49,800 km",
        ),
    ),
    method="compute.order_growth_db_per_1000km of order_frf (locomotive, 1L, KTH, 70 km/h).",
    short="as full (seconds)",
    full="as short",
    compute=_table51,
    reasons={
        "rate1": "the model's order 19 lies above P2 and diminishes at free rolling; which "
        "mechanisms make it grow: the order19 entry (polywear study order19, D59)",
        "rate2": "as rate1: the order19 entry (D59)",
    },
)


# ------------------------------------------------------------------------------------------
# issue 16 item 5: which mechanisms make order 19 grow (polywear study order19, D59)
# ------------------------------------------------------------------------------------------


def _order19(full: bool) -> Outcome:
    from polywear_ros.programs.studies.order19 import order19_study  # noqa: PLC0415

    st = order19_study(full=full)
    free = [s for s in st.sweeps if s.key not in {"speed", "torque", "torque_mean"}]
    free_max = max(
        [s.max_rate for s in free]
        + [r for _, _, r in st.wear_models]
        + [float(st.grids[0].rates_db_per_1000km.max())]
    )
    torque = next(s for s in st.sweeps if s.key == "torque_mean")
    i_t = int(np.argmax(torque.rates_db_per_1000km))
    speed = next(s for s in st.sweeps if s.key == "speed")

    def draw(fig: Any) -> None:
        ax1 = fig.add_subplot(1, 2, 1)
        for s in st.sweeps:
            if s.key in {"torque", "torque_mean"}:
                ax1.plot(s.values, s.rates_db_per_1000km, "o-", ms=3, label=s.label)
        ax1.axhline(0.0, color="k", lw=0.8)
        ax1.axhline(st.field_rates_db_per_1000km[0], color="r", ls="--", label="field")
        ax1.set_xlabel("torque per axle (kN m), 70 km/h")
        ax1.set_ylabel("order 19 (dB / 1000 km)")
        ax1.legend(fontsize=6)
        ax2 = fig.add_subplot(1, 2, 2)
        ax2.plot(speed.values, speed.rates_db_per_1000km, "o-", ms=3)
        ax2.axhline(0.0, color="k", lw=0.8)
        ax2.set_xlabel("speed (km/h), free rolling")

    return Outcome(
        values={"free": free_max, "torque": float(torque.rates_db_per_1000km[i_t])},
        texts={
            "free": f"{free_max:+.3f} (largest in the ranges)",
            "torque": f"{torque.rates_db_per_1000km[i_t]:+.2f} at {torque.values[i_t]:+.1f} kN m",
        },
        notes=(
            "Sweeps (range: rate of order 19 in dB/1000 km; where it turns positive): "
            + "; ".join(f"{r[0]} {r[1]}: {r[2]}; {r[3]}" for r in st.summary_rows()),
            *st.notes,
        ),
        figures=(
            Figure(
                "order19",
                "Order-19 growth rate against the torque (70 km/h) and the speed (dB/1000 km)",
                draw,
            ),
        ),
    )


ORDER19 = Entry(
    name="order19",
    title="Issue 16 item 5: which mechanisms make the field's order 19 grow at 70 km/h",
    reference="seed 5.3, Table 5-1; polywear study order19 (docs/decisions.md D59)",
    seed_values=(
        _sv(
            "free",
            "order-19 growth, 0-27,400 km; ours: the largest rate at 70 km/h free rolling over "
            "track kz/cz, masses, contact stiffness, wear models",
            "dB/1000 km",
            (18.96 - 12.0) / 27.4,
            "0.254",
            1254,
            "reached 18.96 dB after only 27,400 km",
        ),
        _sv(
            "torque",
            "order-19 growth, 0-27,400 km; ours: the largest rate of the eight wheels' mean at "
            "70 km/h under a traction/braking torque of up to full power",
            "dB/1000 km",
            (18.96 - 12.0) / 27.4,
            "0.254",
            1254,
            "reached 18.96 dB after only 27,400 km",
        ),
    ),
    method="programs/studies/order19.order19_study: the Table 5-1 row's rate (linearized KTH "
    "wear FRF of 1L at order 19) with one or two parameters swept around the nominal.",
    short="the coarse sweeps (seconds)",
    full="the fine sweeps with the flexible-track pad and sleeper sweeps (about 2 min)",
    compute=_order19,
    reasons={
        "free": "D59: no free-rolling parameter in its range makes order 19 grow at 70 km/h; "
        "the mechanisms the model lacks (116 Hz frame mode, flexible wheelset and gear, rail "
        "bending between wheelsets) are not swept",
        "torque": "D59: a braking torque (and a traction torque of 17-35 kN m) makes it grow "
        "through the longitudinal creepage; near the adhesion limit the linearization is "
        "outside its range",
    },
)


# ------------------------------------------------------------------------------------------
# Figure 3-10: convergence under FRA 5
# ------------------------------------------------------------------------------------------


def _figure310(full: bool) -> Outcome:
    from polywear_ros.programs.prediction.plans import TrackSpec  # noqa: PLC0415
    from polywear_ros.programs.prediction.studies import convergence_curve  # noqa: PLC0415
    from polywear_ros.programs.prediction.wear_run import WearSettings  # noqa: PLC0415

    model = cp.config_model(TABLE3)
    # the seed's 1000 revolutions at 5 kHz: 1.01 M samples, fed to the accumulator in blocks
    # within D43's 1 M bound (accumulate.feed_in_blocks)
    n = 1000 if full else 4
    wear = WearSettings() if full else WearSettings(nx=12, ny=12)
    track = TrackSpec(
        kind="random", spectrum="fra5", include=("vertical",), wavelength_band_m=(1.0, 50.0), seed=0
    )
    c = convergence_curve(
        model,
        track,
        V70,
        n,
        label="FRA 5 vertical",
        wear=wear,
        output_rate_hz=5000.0 if full else 2000.0,
        progress=False,
    )
    std = np.asarray(c.std_m)
    revs = np.asarray(c.revolutions)
    converged: float | None = None
    reasons: dict[str, str] = {
        "n_conv": "short version: 4 revolutions (FASTSIM 12 x 12) draw the start of the curve; "
        "the count needs --full (1000)"
    }
    if full:
        final = std[-1]
        outside = np.flatnonzero(np.abs(std - final) > 0.1 * final)
        converged = float(revs[outside[-1] + 1]) if outside.size else float(revs[0])
        tail = revs >= 100
        slope = float(np.polyfit(np.log(revs[tail]), np.log(std[tail]), 1)[0])
        reasons = {
            "n_conv": f"D58: no plateau: from 100 revolutions on the std falls as n^{slope:.2f} "
            "(the average of a random wear), so a 'stays within 10 %' count lies near the "
            "run's end; the seed states no criterion for its 1000"
        }

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        ax.loglog(revs, std, marker="." if not full else None)
        ax.axvline(1000, color="k", ls="--", lw=0.7, label="seed: convergent after 1000")
        ax.set_xlabel("revolutions averaged")
        ax.set_ylabel("std of the averaged wear over theta (m)")
        ax.legend()

    return Outcome(
        values={"n_conv": converged},
        reasons=reasons,
        notes=(
            (
                f"Table 3-1 wheelset, vertical FRA 5 (1-50 m), 70 km/h, {n} revolutions; the "
                "count is the first n after which the std stays within 10 % of its last value."
            ),
        ),
        figures=(Figure("figure3_10", "Std of the averaged wear against revolutions", draw),),
    )


FIGURE310 = Entry(
    name="figure3_10",
    title="Figure 3-10: convergence of the averaged wear under FRA 5",
    reference="seed Figure 3-10 (section 3.3.4.2)",
    seed_values=(
        _sv(
            "n_conv",
            "revolutions to a convergent averaged wear",
            "revolutions",
            1000.0,
            "1000",
            585,
            "becomes convergent after 1000 wheel turns",
        ),
    ),
    method="studies.convergence_curve (random vertical FRA 5 track, KTH local wear).",
    short="4 revolutions, FASTSIM 12 x 12 (seconds): the curve's start, no count",
    full="1000 revolutions at 5 kHz (the seed's), FASTSIM 50 x 50: 110 s measured (load 7)",
    compute=_figure310,
    reasons={"n_conv": "D58: the count depends on the 10 % criterion (the seed gives none)"},
)


# ------------------------------------------------------------------------------------------
# Figures 6-10/6-12: the flexible wheelset on straight track (curves and imbalance: missing)
# ------------------------------------------------------------------------------------------


def _figure610(full: bool) -> Outcome:
    from polywear_ros.programs.prediction.studies import predictor_with_track  # noqa: PLC0415

    del full
    model = cp.config_model(FLEX)
    m = 40
    h_oor = cp.order_wear_frf(model, V70, m, "oor")
    h_rail = cp.order_wear_frf(model, V70, m, "rail_vertical")
    e = np.zeros(m, dtype=complex)
    e[9] = h_rail[9] * 0.1e-3
    sine = predictor_with_track(np.zeros(4096), h_oor, e, 1e6, 10).order_level_db[-1]
    white = predictor_with_track(np.zeros(4096), h_oor, h_rail * 1e-6, 1e6, 10).order_level_db[-1]
    orders = np.arange(1, m + 1)
    o9 = float(white[8] - 0.5 * (white[7] + white[9]))

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        ax.plot(orders, sine, marker=".", label="rail C/10, 0.1 mm (Figure 6-10)")
        ax.plot(orders, white, marker=".", label="flat rail input 1 um per order (Figure 6-12 a)")
        ax.set_xlabel("order")
        ax.set_ylabel("level after 10 iterations (dB re 1 um)")
        ax.legend()

    return Outcome(
        values={
            "c10": float(np.argmax(sine) + 1),
            "white": float(np.argmax(white[:_WHITE_ORDERS]) + 1),
            "order9": o9,
        },
        texts={
            "c10": f"{np.argmax(sine) + 1}",
            "white": f"{np.argmax(white[:_WHITE_ORDERS]) + 1} (orders 1-20)",
            "order9": f"{o9:+.2f} dB over its neighbours",
        },
        notes=(
            (
                "wheelset_flexible (Table 6-1 + modal wheelset, D11), straight track, 70 km/h, "
                "KTH local, predictor_with_track, 10 iterations, k = 1e6 (39,250 km)."
            ),
        ),
        figures=(Figure("figure6_10_12", "Order levels after 10 iterations (dB re 1 um)", draw),),
    )


FIGURE610 = Entry(
    name="figure6_10_12_straight",
    title="Figures 6-10/6-12 (a): the flexible wheelset on straight track, 39,250 km",
    reference="seed Figures 6-10 and 6-12 (a) (section 6.5)",
    seed_values=(
        _sv(
            "c10",
            "developed order, rail C/10 0.1 mm",
            "order",
            10.0,
            "10",
            1635,
            "the wheel polygonization will be exactly 10",
        ),
        _sv(
            "white",
            "developed order, white noise",
            "order",
            6.0,
            "6",
            1674,
            "the developed order of 6 appearing in all the scenarios",
        ),
        _sv(
            "order9",
            "order 9 developed (a peak over orders 8 and 10)",
            "dB",
            None,
            "a peak at order 9",
            1678,
            "another development in the 9th order",
        ),
    ),
    method="predictor_with_track with order_frf of wheelset_flexible (OOR and rail).",
    short="as full (seconds)",
    full="as short: the predictor runs the seed's 39,250 km",
    compute=_figure610,
    reasons={
        "c10": "agrees",
        "white": "agrees below order 20 (P2 28.6 Hz: order 5.8); D58: with our flat input per "
        "order the levels rise again towards order 40 (P1); the seed's spectrum does not",
        "order9": "the seed does not know its cause; ours shows no peak at 9 where the value "
        "is negative",
    },
)


def _has_parameter(config: str, name: str) -> Any:
    def check() -> bool:
        return name in cp.config_model(config).parameters

    return check


def _requires(name: str, description: str, check: Callable[[], bool] | None = None) -> Any:
    from polywear_ros.programs.reproduce.registry import (  # noqa: PLC0415
        Requirement,
        registered_model,
    )

    return Requirement(name, description, check or registered_model(name))


_CURVE_RADII: tuple[float | None, ...] = (None, 1200.0, 900.0, 600.0, 300.0)
_CURVE_KEYS = ("straight", "r1200", "r900", "r600", "r300")
_CURVE_ORDERS = 20  # the growth compared on orders 1-20 (the seed's Figure 6-12 axis)
_CURVE_K = 1e6  # 10 iterations x 1e6 x C = 39,270 km (seed: 39,250 km)
_CURVE_OOR_M = 1e-6  # initial OOR: 1 um in every order 1-20, random phases (seed 0)


def _curve_scenario(
    model: Any, radius_m: float | None, initial: Any, *, full: bool
) -> tuple[list[Any], int | None, float]:
    """One Figure 6-12 scenario in the prediction loop, iteration by iteration.

    Returns the order levels (wheels, orders) of OOR^0..OOR^i up to the last iteration
    without contact loss, the 1-based iteration that lost contact (None: none) and the mean
    radial wear of the first iteration (m).
    """
    import warnings  # noqa: PLC0415

    from polywear_ros.physics.dynamics import ContactLossWarning  # noqa: PLC0415
    from polywear_ros.programs.prediction.predict import run_prediction  # noqa: PLC0415
    from polywear_ros.programs.prediction.wear_run import WearSettings  # noqa: PLC0415

    revs, rate = (5, 5000.0) if full else (2, 2000.0)
    wear = WearSettings() if full else WearSettings(nx=12, ny=12)
    settling = 0.3
    # the curve covers the whole run (lead-in and revolutions, with a margin)
    length = V70 * settling + 1.2 * revs * _circ(model) + 5.0
    operating = cp.curve_operating_profile(model, radius_m, length)
    current = dict(zip(model.wheel_ids, initial, strict=True))
    levels: list[Any] = []
    lost_at: int | None = None
    mean_wear = math.nan
    for i in range(10):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ContactLossWarning)
            res = run_prediction(
                model,
                current,
                iterations=1,
                speed_mps=V70,
                amplification=_CURVE_K,
                revolutions_per_iteration=revs,
                settling_s=settling,
                output_rate_hz=rate,
                wear=wear,
                operating=operating,
                progress=False,
            )
        if not levels:
            levels.append(res.order_level_db[0])
            mean_wear = float(np.mean(res.mean_radial_wear_m[0]))
        if bool(np.any(res.contact_lost[-1])):
            lost_at = i + 1
            break
        levels.append(res.order_level_db[-1])
        current = dict(zip(model.wheel_ids, res.profiles_m[-1], strict=True))
    return levels, lost_at, mean_wear


def _curves(full: bool) -> Outcome:
    from polywear_ros.physics.oor.profile import GRID_SIZE  # noqa: PLC0415
    from polywear_ros.programs.prediction.evolution import synthesize_orders  # noqa: PLC0415

    model = cp.config_model(FLEX)
    circ_km = _circ(model) * _CURVE_K / 1e3
    rng = np.random.default_rng(0)
    m = _CURVE_ORDERS
    oor = synthesize_orders(_CURVE_OOR_M * np.exp(1j * rng.uniform(0, 2 * math.pi, m)), GRID_SIZE)
    initial = np.stack([oor] * len(model.wheel_ids))
    values: dict[str, float | None] = {}
    texts: dict[str, str] = {}
    reasons: dict[str, str] = {}
    growth: dict[str, Any] = {}
    rows = []
    rates: dict[str, float] = {}
    lost_km: dict[str, float | None] = {}
    for key, radius in zip(_CURVE_KEYS, _CURVE_RADII, strict=True):
        levels, lost_at, mean_wear = _curve_scenario(model, radius, initial, full=full)
        n_done = len(levels) - 1
        km = n_done * circ_km
        g = np.asarray(levels[-1][0, :m] - levels[0][0, :m])  # wheel 1L, dB
        growth[key] = g
        dom = int(np.argmax(g)) + 1
        rates[key] = float(g[dom - 1]) / (km / 1e3) if km > 0 else math.nan
        lost_km[key] = None if lost_at is None else km
        values[f"dom_{key}"] = float(dom)
        texts[f"dom_{key}"] = f"{dom} (+{g[dom - 1]:.1f} dB over {km:,.0f} km)"
        if dom != 6:
            reasons[f"dom_{key}"] = (
                f"differs: order {dom}; the loop is excited by a 1 um-per-order initial OOR, not "
                "the seed's equal-energy rail noise (a random rail needs about 1000 revolutions "
                "per iteration, Figure 3-10); P2 28.6 Hz lies at order 5.8 at 70 km/h"
                + ("; why the curve moves it is not analysed" if radius else "")
            )
        else:
            reasons[f"dom_{key}"] = "agrees"
        label = "straight" if radius is None else f"R {radius:g} m"
        rows.append(
            (
                label,
                dom,
                f"{g[dom - 1]:.1f}",
                f"{rates[key]:.3f}",
                f"{mean_wear * 1e3:.4f}",
                f"{km:,.0f}",
                "-" if lost_at is None else f"iteration {lost_at}",
            )
        )
    order = list(_CURVE_KEYS)
    monotone = all(rates[a] < rates[b] for a, b in itertools.pairwise(order))
    values["faster"] = rates["r300"] / rates["straight"]
    texts["faster"] = (
        ("yes" if monotone else "not monotone")
        + ": "
        + ", ".join(f"{k} {rates[k]:.3f}" for k in order)
        + " dB per 1000 km (fastest order)"
    )
    reasons["faster"] = (
        "agrees: the fastest order grows faster on every smaller radius"
        if monotone
        else "differs: the growth rate is not monotone in the radius (see the table)"
    )
    values["r300_km"] = lost_km["r300"]
    if lost_km["r300"] is not None:
        texts["r300_km"] = f"{lost_km['r300']:,.0f} (the next iteration loses contact)"
    if lost_km["r300"] is None:
        reasons["r300_km"] = "no contact loss on R 300 m within 39,270 km in our loop"
    else:
        reasons["r300_km"] = (
            "not analysed: the distance to contact loss depends on the starting level (ours: "
            "an initial OOR of 1 um per order, not tuned; the seed's: rail noise scaled by "
            "1e-12) and on the cant, which the seed does not give"
        )
    orders = np.arange(1, m + 1)

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        for key, radius in zip(_CURVE_KEYS, _CURVE_RADII, strict=True):
            ax.plot(
                orders,
                growth[key],
                marker=".",
                label="straight" if radius is None else f"R {radius:g} m",
            )
        ax.axvline(6, color="k", ls="--", lw=0.7, label="seed: order 6 dominant")
        ax.set_xlabel("order")
        ax.set_ylabel("growth of the order level, 1L (dB)")
        ax.legend()

    revs, rate = (5, 5000) if full else (2, 2000)
    return Outcome(
        values=values,
        texts=texts,
        reasons=reasons,
        notes=(
            (
                f"wheelset_flexible, 70 km/h, KTH local wear, the prediction loop "
                f"(run_prediction with an operating profile, D52): {revs} revolutions per "
                f"iteration at {rate} Hz, k = 1e6, up to 10 iterations ({10 * circ_km:,.0f} km) "
                "or the first iteration that loses contact; perfect track, the initial OOR "
                "1 um in each order 1-20 (random phases, seed 0) on both wheels; each curve "
                "from the run start with the equilibrium cant 2 b0 V^2 / (g R) up to 150 mm "
                "(the seed gives no cant: 48, 64, 96, 150 mm) and the 822 N m traction torque "
                "(D11) on the axle, also on the straight track."
            ),
            (
                "Order 1 from the wheelset imbalance is not here: the curves run the balanced "
                "wheelset; the imbalance is in the entry figure6_12_order1 (D60)."
            ),
        ),
        figures=(
            Figure(
                "figure6_12_curves",
                "Growth of the order levels over the run per radius (dB, wheel 1L)",
                draw,
            ),
        ),
        tables=(
            (
                (
                    "Per scenario (wheel 1L; growth = level after the run minus the initial "
                    "0 dB re 1 um)"
                ),
                (
                    "track",
                    "dominant order",
                    "growth (dB)",
                    "growth rate (dB / 1000 km)",
                    "mean radial wear per iteration (mm)",
                    "distance run (km)",
                    "contact lost",
                ),
                tuple(rows),
            ),
        ),
    )


def _operating_curves_available() -> bool:
    try:
        from polywear_ros.programs.prediction.operating import RouteSection  # noqa: PLC0415
    except ImportError:
        return False
    return "radius_m" in RouteSection.__dataclass_fields__


CURVES = Entry(
    name="figure6_12_curves",
    title="Figure 6-12 (a-e): straight track and curves R 1200/900/600/300 m, 39,250 km",
    reference="seed Figure 6-12 (a)-(e) (section 6.5.2)",
    seed_values=(
        _sv(
            "faster",
            "growth faster on smaller radii (ours: the fastest order's dB per 1000 km, "
            "R 300 m over straight)",
            "-",
            None,
            "faster for smaller R",
            1667,
            "the smaller the curve radius is, the faster",
        ),
        _sv(
            "r300_km",
            "R 300 m: distance before contact loss",
            "km",
            27475.0,
            "27,475 km",
            1648,
            "only 27,475 km is run",
        ),
        *(
            _sv(
                f"dom_{key}",
                f"dominant growing order, {label}",
                "order",
                6.0,
                "6",
                1676,
                "the 6th order is always the most dominant for all scenarios",
            )
            for key, label in zip(
                _CURVE_KEYS,
                ("straight", "R 1200 m", "R 900 m", "R 600 m", "R 300 m"),
                strict=True,
            )
        ),
    ),
    method="the prediction loop with an operating profile (D52): a curve of radius R with cant "
    "and the 822 N m traction torque (traction_torque_nm), iteration by iteration until contact "
    "is lost.",
    short="2 revolutions per iteration at 2 kHz, FASTSIM 12 x 12, up to 10 iterations (3 s)",
    full="5 revolutions per iteration at 5 kHz, FASTSIM 50 x 50, up to 10 iterations: 36 s "
    "measured (load 7)",
    compute=_curves,
    requires=(
        _requires(
            "operating_profiles",
            "a route of curves with cant in the prediction loop (issue 16 item 1)",
            _operating_curves_available,
        ),
    ),
)

_ORDER1_GRADE_MPS = 6.3e-3  # balance grade G 6.3 (ISO 1940-1), e omega_max (m/s): D60
_ORDER1_VMAX_MPS = 120.0 / 3.6  # the service speed of the grade (assumption, D60)


def _imbalance_available() -> bool:
    from polywear_ros.physics.dynamics.models import wheelset_cosleeper  # noqa: PLC0415

    return "wheelset.imbalance_kg_m" in wheelset_cosleeper.WHEELSET_SPECS


def _order1(full: bool) -> Outcome:
    """Figure 6-12's order 1: the straight-track loop with and without a wheelset imbalance."""
    import warnings  # noqa: PLC0415

    from polywear_ros.physics.dynamics import ContactLossWarning  # noqa: PLC0415
    from polywear_ros.physics.oor.profile import GRID_SIZE  # noqa: PLC0415
    from polywear_ros.programs.prediction.evolution import synthesize_orders  # noqa: PLC0415
    from polywear_ros.programs.prediction.predict import run_prediction  # noqa: PLC0415
    from polywear_ros.programs.prediction.wear_run import WearSettings  # noqa: PLC0415

    model = cp.config_model(FLEX)
    r0 = model.parameters["wheelset.radius_m"]
    u_grade = model.parameters["wheelset.mass_kg"] * _ORDER1_GRADE_MPS / (_ORDER1_VMAX_MPS / r0)
    rng = np.random.default_rng(0)
    m = _CURVE_ORDERS
    oor = synthesize_orders(_CURVE_OOR_M * np.exp(1j * rng.uniform(0, 2 * math.pi, m)), GRID_SIZE)
    initial = dict(zip(model.wheel_ids, np.stack([oor] * len(model.wheel_ids)), strict=True))
    revs, rate = (5, 5000.0) if full else (2, 2000.0)
    wear = WearSettings() if full else WearSettings(nx=12, ny=12)
    settling = 0.3
    length = V70 * settling + 1.2 * revs * _circ(model) + 5.0
    operating = cp.curve_operating_profile(model, None, length)
    iterations = 10
    final: dict[float, Any] = {}
    lost: dict[float, bool] = {}
    for u in (0.0, u_grade, 10.0 * u_grade):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ContactLossWarning)
            res = run_prediction(
                model.with_parameters(wheelset__imbalance_kg_m=u),
                initial,
                iterations=iterations,
                speed_mps=V70,
                amplification=_CURVE_K,
                revolutions_per_iteration=revs,
                settling_s=settling,
                output_rate_hz=rate,
                wear=wear,
                operating=operating,
                progress=False,
            )
        final[u] = np.asarray(res.profiles_m[-1])
        lost[u] = bool(np.any(res.contact_lost))
    km = iterations * _circ(model) * _CURVE_K / 1e3

    def added(u: float) -> Any:
        """Order amplitudes (m) of the OOR the imbalance adds, wheel 1L, orders 0..m."""
        d = final[u][0] - final[0.0][0]
        return 2.0 * np.abs(np.fft.rfft(d)[: m + 1]) / d.size

    a1 = added(u_grade)
    a10 = added(10.0 * u_grade)
    dom = int(np.argmax(a1[1:])) + 1
    values: dict[str, float | None] = {"order1": float(a1[1] * 1e6)}
    texts = {
        "order1": (
            f"order 1 develops: {a1[1] * 1e6:.2f} um of order 1 added over {km:,.0f} km "
            f"(U = {u_grade:.2f} kg m; the largest order of the added OOR: {dom}; 10 U: "
            f"{a10[1] * 1e6:.2f} um, x {a10[1] / a1[1]:.1f})"
        )
    }
    agrees = dom == 1 and a1[1] > 0.0 and not any(lost.values())
    reasons = {
        "order1": (
            "agrees: the imbalance wears an order-1 OOR that grows with the distance run, in "
            "proportion to U; the seed gives no imbalance value, ours is assumed (G 6.3, D60)"
            if agrees
            else f"differs: the largest order the imbalance adds is {dom}"
        )
    }
    return Outcome(
        values=values,
        texts=texts,
        reasons=reasons,
        notes=(
            (
                f"wheelset_flexible with the wheelset imbalance of docs/decisions.md D60 "
                f"(U = M e = {u_grade:.3f} kg m: balance grade G 6.3 at 120 km/h, an "
                "assumption), straight track, 70 km/h, the 822 N m traction torque, KTH local "
                f"wear, the prediction loop: {iterations} iterations of {revs} revolutions at "
                f"{rate:g} Hz, k = 1e6 ({km:,.0f} km), the initial OOR 1 um in each order "
                "1-20 (random phases, seed 0) on both wheels, as figure6_12_curves. Ours is "
                "the order-1 amplitude of the final OOR with the imbalance minus the balanced "
                "run's (wheel 1L): the OOR the imbalance adds. Its phase is locked to the "
                "imbalance, so the order-1 level itself may first fall (an initial order 1 of "
                "another phase is worn away) before it grows."
            ),
        ),
    )


ORDER1 = Entry(
    name="figure6_12_order1",
    title="Figure 6-12: order 1 from the wheelset imbalance",
    reference="seed Figure 6-12 (section 6.5.2), 6.2",
    seed_values=(
        _sv(
            "order1",
            "order 1 develops (imbalance): ours the order-1 OOR the imbalance adds",
            "um",
            None,
            "order 1 grows",
            1674,
            "there is always a development in the 1st order",
        ),
    ),
    method="the Figure 6-12 predictor (straight track) with and without a wheelset imbalance "
    "(D60): the order-1 OOR the imbalance adds.",
    short="10 iterations x 2 revolutions at 2 kHz, FASTSIM 12 x 12, three runs (U = 0, U, 10 U)",
    full="10 iterations x 5 revolutions at 5 kHz, FASTSIM 50 x 50, three runs",
    compute=_order1,
    requires=(
        _requires(
            "wheelset_imbalance",
            "a wheelset imbalance model (a mass offset of the wheelset centre: the order-1 force)",
            _imbalance_available,
        ),
    ),
)

FRAME116 = Entry(
    name="bogie_frame_116",
    title="Figure 5-23: the 23rd order excites the bogie frame's 116 Hz mode",
    reference="seed 5.4.4, Figure 5-23",
    seed_values=(
        _sv(
            "f_frame",
            "vertical mode of the bogie frame",
            "Hz",
            116.0,
            "116 Hz",
            1450,
            "the vertical vibration mode of the bogie frame is 116 Hz",
        ),
    ),
    method="model_modes of a locomotive with a flexible bogie frame.",
    short="-",
    full="-",
    compute=None,
    requires=(
        _requires(
            "locomotive_flexible_frame",
            "a flexible bogie frame (the rigid frame "
            "on 2.9 MN/m springs has its modes at 6-15 Hz, D9)",
        ),
    ),
)

GEAR = Entry(
    name="locomotive_flexible_wheelset",
    title="Chapter 5: the locomotive's flexible wheelset with its big gear",
    reference="seed 5.4.1, Figure 5-14",
    seed_values=(
        _sv(
            "gear",
            "flexible wheelset with the big gear in the locomotive",
            "-",
            None,
            "modelled",
            1305,
            "The wheelset with a big gear attached is modelled as a flexible",
        ),
    ),
    method="the locomotive with modal wheelsets and a gear mesh.",
    short="-",
    full="-",
    compute=None,
    requires=(
        _requires(
            "locomotive_flexible_wheelset",
            "the flexible wheelset with a gear "
            "mesh in the locomotive (wheelset_flexible is a single wheelset)",
        ),
    ),
)

TRACK4 = Entry(
    name="flexible_track_four_wheelsets",
    title="Chapter 7: rail bending between adjacent wheelsets",
    reference="seed 7.1, 2.x (literature)",
    seed_values=(
        _sv(
            "bending",
            "local rail bending between wheelsets",
            "-",
            None,
            "asked",
            1705,
            "whether the local rail bending modes can be excited",
        ),
    ),
    method="the locomotive's four wheelsets on the flexible track.",
    short="-",
    full="-",
    compute=None,
    requires=(
        _requires(
            "locomotive_flexible_track",
            "the flexible track under the four wheelsets (wheelset_flexible_track carries one)",
        ),
    ),
)

STIFF100 = Entry(
    name="contact_stiffness_100x",
    title="Chapter 6: flexible-wheelset modes appear with 100 x the contact stiffness",
    reference="seed 6.3.2",
    seed_values=(
        _sv(
            "excited",
            "flexible modes excited on track with 100 x contact stiffness",
            "-",
            None,
            "excited",
            1588,
            "100 times the normal value",
        ),
    ),
    method="the wheelset_flexible FRFs with the normal contact stiffness x100 and the patch "
    "unchanged.",
    short="-",
    full="-",
    compute=None,
    requires=(
        _requires(
            "contact.normal_stiffness_factor",
            "a normal-contact stiffness factor "
            "that leaves the patch unchanged (the Hertz stiffness follows from E and "
            "the curvatures; E x 1000 would also shrink the patch 10 x)",
            _has_parameter(FLEX, "contact.normal_stiffness_factor"),
        ),
    ),
)

SLEEPER = Entry(
    name="figure3_15_16",
    title="Figures 3-15/3-16: FRA 5 with sleeper passing 0.6 m, 1000 revolutions, k = 1e4",
    reference="seed Figures 3-15 and 3-16 (section 3.3.7)",
    seed_values=(
        _sv(
            "dominant",
            "dominant order, vertical FRA 5 (as Figure 3-8)",
            "order",
            11.0,
            "11",
            648,
            "with the 11th order growing the most dominantly",
        ),
    ),
    method="the prediction loop, Table 3-1 wheelset with sleeper passing, FRA 5 per iteration.",
    short="-",
    full="-",
    compute=None,
    requires=(
        _requires(
            "track.sleeper_passing_eps",
            "sleeper passing in the Table 3-1 "
            "co-running sleeper model (only the locomotive has it, D9)",
            _has_parameter(TABLE3, "track.sleeper_passing_eps"),
        ),
    ),
)


# ------------------------------------------------------------------------------------------
# Figure 7-11: P1 on rigid and flexible track
# ------------------------------------------------------------------------------------------


def _figure711(full: bool) -> Outcome:
    import yaml  # noqa: PLC0415

    from polywear_ros.physics.dynamics import load_model  # noqa: PLC0415

    doc = yaml.safe_load((REPO_ROOT / "config" / "wheelset_flexible_track.yaml").read_text())
    section = doc["/**"]["ros__parameters"]["dynamics"]
    rigid = load_model({**section, "track": {**section["track"], "kind": "rigid"}})
    f = np.arange(100.0, 2000.0, 2.0) if full else np.arange(100.0, 1200.0, 10.0)
    p1_rigid, _, amp_r = cp.frf_peak_hz(rigid, V70, f)
    values: dict[str, float | None] = {"rigid": p1_rigid, "flexible": None}
    reasons = {}
    amp_f = None
    if full:
        flex = cp.config_model("wheelset_flexible_track.yaml")
        p1_flex, _, amp_f = cp.frf_peak_hz(flex, V70, f)
        values["flexible"] = p1_flex
    else:
        reasons["flexible"] = (
            "short version: the flexible track's FRF (1752 states) runs only with --full"
        )

    def draw(fig: Any) -> None:
        ax = fig.add_subplot(1, 1, 1)
        ax.semilogy(f, amp_r, label=f"rigid track (P1 {p1_rigid:.0f} Hz; seed 189 Hz)")
        if amp_f is not None:
            ax.semilogy(f, amp_f, label="flexible track (seed 726 Hz)")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("|N / z_rail| (N/m)")
        ax.legend()

    return Outcome(
        values=values,
        reasons=reasons,
        notes=(
            (
                "Table 6-1 wheelset on the Table 7-1 track (wheelset_flexible_track, D11) and on "
                "a rigid track; P1 is the largest |N/z| between 100 and 1200 Hz (2000 Hz for the "
                "flexible track, --full)."
            ),
        ),
        figures=(Figure("figure7_11", "Normal-force FRF (N/m) against frequency (Hz)", draw),),
    )


FIGURE711 = Entry(
    name="figure7_11_p1",
    title="Figure 7-11: P1 on a rigid and on the flexible track",
    reference="seed Figure 7-11 (section 7.4)",
    seed_values=(
        _sv("rigid", "P1, rigid track", "Hz", 189.0, "189 Hz", 1858, "from 189 Hz to 726 Hz"),
        _sv("flexible", "P1, flexible track", "Hz", 726.0, "726 Hz", 1858, "from 189 Hz to 726 Hz"),
    ),
    method="frf_peak_hz of wheelset_flexible_track (track kind rigid / flexible).",
    short="rigid track only, 10 Hz grid (seconds)",
    full="both tracks, 2 Hz grid to 2000 Hz (the 1752-state FRF): 40-80 s measured",
    compute=_figure711,
    reasons={
        "rigid": "D58: one Table 6-1 wheelset (4560 kg unsprung) on Hertz springs; the seed ran "
        "the locomotive (3114 kg wheelsets: x sqrt(4560/3114) = 1.21 would give about 170 Hz)",
        "flexible": "D58: one wheelset on 60 m of Table 7-1 track (the seed: the locomotive); "
        "ours lies near 1430 Hz, not analysed further",
    },
)


ENTRIES: tuple[Entry, ...] = (
    STATIC,
    P2,
    TABLE43,
    TABLE44,
    FIGURE47,
    MEASURED8,
    TABLE45,
    FIGURE38,
    TENDENCY,
    FIGURE313,
    FIGURE310,
    SLEEPER,
    EFFECTS,
    TABLE51,
    ORDER19,
    FIGURE610,
    CURVES,
    ORDER1,
    STIFF100,
    FRAME116,
    GEAR,
    TRACK4,
    FIGURE711,
)
"""Every seed result of the page, in the seed's order of chapters where possible."""


def entry_names() -> list[str]:
    """The names of :data:`ENTRIES` (``--only``)."""
    return [e.name for e in ENTRIES]
