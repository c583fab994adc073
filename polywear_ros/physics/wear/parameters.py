"""Constants of the four wear models of seed Table 4-1, in SI units.

The defaults below are the seed's numbers (Table 4-1, Table 4-3) with the unit slips of
reference/model_parameters.md corrected explicitly:

- USFD severe regime: the seed prints a constant wear rate of ``55.0e-9`` kg/(m m^2). The mild
  line evaluated at the boundary is 5.3e-9 kg/(N m) * 10.4e6 N/m^2 = 55.1e-3 kg/(m m^2), and the
  original USFD constant is 55.0 ug/(m mm^2) = 55.0e-3 kg/(m m^2). ``usfd_severe_rate`` is
  55.0e-3.
- USFD catastrophic regime: the seed prints ``61.9 Tgamma/A * 1e-9`` and drops the offset. The
  published form is 61.9*(Tgamma/A) - 4778.7 in ug/(m mm^2) with Tgamma/A in N/mm^2; with
  1 ug/(m mm^2) = 1e-3 kg/(m m^2) and 1 N/mm^2 = 1e6 N/m^2 it is
  61.9e-9 * (Tgamma/A [N/m^2]) - 4.7787 kg/(m m^2).
- Zobory regime boundary: the seed prints E_dot < 4e-6 N m/(s m^2), which every real contact
  exceeds by twelve orders of magnitude (E_dot = V Tgamma/A is about 3e6 W/m^2 for the inputs of
  Table 4-3, which the seed calls mild). The boundary is read as 4e6 W/m^2 (4 W/mm^2); it is an
  assumption, kept in config/wear_models.yaml with that reason.
- KTH: Table 4-1 gives ranges; the severe and catastrophic coefficients are the midpoints of the
  ranges (assumption), the mild one is Table 4-3's 5e-4.

The kernels take the constants as a flat float64 array (:meth:`WearParameters.to_array`, indices
``P_*``), so that numba code needs no Python objects.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from polywear_ros.core.errors import ConfigError, InputError

__all__ = [
    "DEFAULT_DENSITY_KGPM3",
    "DEFAULT_FRICTION",
    "DEFAULT_HARDNESS_PA",
    "DEFAULT_LONGITUDINAL_ELEMENTS",
    "WearConfig",
    "WearMaterial",
    "WearParameters",
    "load_wear_config",
    "load_wear_parameters",
]

#: Wheel steel density of seed Table 4-3 [kg/m^3].
DEFAULT_DENSITY_KGPM3 = 7850.0
#: Material hardness of seed Table 4-3 [Pa] (2.94 GPa).
DEFAULT_HARDNESS_PA = 2.94e9
#: Friction coefficient of seed Table 4-3 [-].
DEFAULT_FRICTION = 0.3
#: Number of longitudinal elements m of seed Table 4-3 [-].
DEFAULT_LONGITUDINAL_ELEMENTS = 51

# Indices of the flat parameter array used by the numba kernels.
P_BRR_K = 0  # mild coefficient [m^2/N]
P_BRR_T1 = 1  # mild / plateau boundary in T gamma [N]
P_BRR_PLATEAU = 2  # plateau wear rate times D [m^2]
P_BRR_T2 = 3  # plateau / severe boundary [N]
P_BRR_SLOPE = 4  # severe slope [m^2/N]
P_BRR_OFFSET = 5  # severe offset [m^2]
P_KTH_K1 = 6  # mild coefficient [-]
P_KTH_K2 = 7  # severe coefficient (0.2 <= s <= 0.7 m/s) [-]
P_KTH_K3 = 8  # catastrophic coefficient (p_z >= 0.8 H) [-]
P_KTH_S_LO = 9  # lower sliding velocity of the severe band [m/s]
P_KTH_S_HI = 10  # upper sliding velocity of the severe band [m/s]
P_KTH_P_RATIO = 11  # pressure / hardness ratio of the catastrophic regime [-]
P_USFD_K = 12  # mild coefficient [kg/(N m)]
P_USFD_I1 = 13  # mild / severe boundary in T gamma / A [N/m^2]
P_USFD_SEVERE = 14  # severe constant wear rate [kg/(m m^2)]
P_USFD_I2 = 15  # severe / catastrophic boundary [N/m^2]
P_USFD_SLOPE = 16  # catastrophic slope [kg/(N m)]
P_USFD_OFFSET = 17  # catastrophic offset [kg/(m m^2)]
P_ZOB_K1 = 18  # mild coefficient [kg/(N m)]
P_ZOB_K2 = 19  # severe coefficient [kg/(N m)]
P_ZOB_E = 20  # mild / severe boundary in E_dot [W/m^2]
N_PARAMETERS = 21


@dataclass(frozen=True)
class WearParameters:
    """The constants of the four wear models (seed Table 4-1), SI units.

    Attributes:
        brr_k_mild_m2pn: BRR mild coefficient K_BRR, wear rate*D = K Tgamma for Tgamma < T1 [m^2/N].
        brr_t1_n: BRR mild/plateau boundary in Tgamma [N].
        brr_plateau_m2: BRR plateau, wear rate*D for T1 <= Tgamma <= T2 [m^2].
        brr_t2_n: BRR plateau/severe boundary [N].
        brr_severe_slope_m2pn: BRR severe slope (1.19e-12) [m^2/N].
        brr_severe_offset_m2: BRR severe offset (-154e-12) [m^2].
        kth_k_mild: KTH mild coefficient [-].
        kth_k_severe: KTH coefficient for s_lo <= s <= s_hi and p_z < ratio*H [-].
        kth_k_catastrophic: KTH coefficient for p_z >= ratio*H [-].
        kth_sliding_low_mps: Lower sliding velocity of the KTH severe band [m/s].
        kth_sliding_high_mps: Upper sliding velocity of the KTH severe band [m/s].
        kth_pressure_ratio: Pressure/hardness ratio starting the KTH catastrophic regime [-].
        usfd_k_mild_kgpnm: USFD mild coefficient K_USFD [kg/(N m)].
        usfd_i1_pa: USFD mild/severe boundary in Tgamma/A [N/m^2].
        usfd_severe_rate: USFD severe constant wear rate [kg/(m m^2)].
        usfd_i2_pa: USFD severe/catastrophic boundary [N/m^2].
        usfd_catastrophic_slope_kgpnm: USFD catastrophic slope [kg/(N m)].
        usfd_catastrophic_offset: USFD catastrophic offset [kg/(m m^2)].
        zobory_k_mild_kgpnm: Zobory mild coefficient [kg/(N m)].
        zobory_k_severe_kgpnm: Zobory severe coefficient [kg/(N m)].
        zobory_e_boundary_wpm2: Zobory mild/severe boundary in E_dot [W/m^2].
    """

    brr_k_mild_m2pn: float = 0.25e-12
    brr_t1_n: float = 100.0
    brr_plateau_m2: float = 25.0e-12
    brr_t2_n: float = 200.0
    brr_severe_slope_m2pn: float = 1.19e-12
    brr_severe_offset_m2: float = -154.0e-12
    kth_k_mild: float = 5.0e-4
    kth_k_severe: float = 35.0e-4
    kth_k_catastrophic: float = 350.0e-4
    kth_sliding_low_mps: float = 0.2
    kth_sliding_high_mps: float = 0.7
    kth_pressure_ratio: float = 0.8
    usfd_k_mild_kgpnm: float = 5.3e-9
    usfd_i1_pa: float = 10.4e6
    usfd_severe_rate: float = 55.0e-3
    usfd_i2_pa: float = 77.2e6
    usfd_catastrophic_slope_kgpnm: float = 61.9e-9
    usfd_catastrophic_offset: float = -4778.7e-3
    zobory_k_mild_kgpnm: float = 7.0e-10
    zobory_k_severe_kgpnm: float = 21.0e-10
    zobory_e_boundary_wpm2: float = 4.0e6

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InputError(f.name, value, "a finite number")
            if f.name not in {"brr_severe_offset_m2", "usfd_catastrophic_offset"} and value < 0:
                raise InputError(f.name, value, "a finite number >= 0")
        if not self.brr_t1_n <= self.brr_t2_n:
            raise InputError("brr_t2_n", self.brr_t2_n, f">= brr_t1_n = {self.brr_t1_n}")
        if not self.usfd_i1_pa <= self.usfd_i2_pa:
            raise InputError("usfd_i2_pa", self.usfd_i2_pa, f">= usfd_i1_pa = {self.usfd_i1_pa}")
        if not self.kth_sliding_low_mps <= self.kth_sliding_high_mps:
            raise InputError(
                "kth_sliding_high_mps",
                self.kth_sliding_high_mps,
                f">= kth_sliding_low_mps = {self.kth_sliding_low_mps}",
            )

    def to_array(self) -> np.ndarray:
        """Pack the constants into the flat float64 array the numba kernels read.

        Returns:
            Array of length ``N_PARAMETERS`` in the order of the ``P_*`` indices.
        """
        return np.array(
            [
                self.brr_k_mild_m2pn,
                self.brr_t1_n,
                self.brr_plateau_m2,
                self.brr_t2_n,
                self.brr_severe_slope_m2pn,
                self.brr_severe_offset_m2,
                self.kth_k_mild,
                self.kth_k_severe,
                self.kth_k_catastrophic,
                self.kth_sliding_low_mps,
                self.kth_sliding_high_mps,
                self.kth_pressure_ratio,
                self.usfd_k_mild_kgpnm,
                self.usfd_i1_pa,
                self.usfd_severe_rate,
                self.usfd_i2_pa,
                self.usfd_catastrophic_slope_kgpnm,
                self.usfd_catastrophic_offset,
                self.zobory_k_mild_kgpnm,
                self.zobory_k_severe_kgpnm,
                self.zobory_e_boundary_wpm2,
            ],
            dtype=np.float64,
        )

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], source: str = "<mapping>") -> WearParameters:
        """Build the parameters from a nested mapping ``{model: {name: value}}``.

        The keys are those of config/wear_models.yaml: ``brr.k_mild_m2pn`` becomes the field
        ``brr_k_mild_m2pn``. Missing keys keep their defaults; unknown keys are errors.

        Args:
            mapping: Nested mapping, e.g. the ``wear`` block of the ROS parameter file.
            source: Where the mapping came from, for error messages.

        Returns:
            The validated parameter set.

        Raises:
            ConfigError: On an unknown key or a value that is not a finite number in range.
            The ``material`` block is skipped (see :class:`WearMaterial`).
        """
        known = {f.name for f in fields(cls)}
        values: dict[str, float] = {}
        for model, block in mapping.items():
            if model == "material":
                continue  # read by WearMaterial.from_mapping
            if not isinstance(block, Mapping):
                raise ConfigError(source, str(model), block, "a mapping of wear constants")
            for name, value in block.items():
                key = f"{model}_{name}"
                if key not in known:
                    raise ConfigError(
                        source, f"{model}.{name}", value, f"one of {sorted(known)} (model_name)"
                    )
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ConfigError(source, f"{model}.{name}", value, "a finite number")
                values[key] = float(value)
        try:
            return cls(**values)
        except InputError as exc:
            name = exc.input_name.replace("_", ".", 1)
            raise ConfigError(source, name, exc.value, exc.expected) from exc


@dataclass(frozen=True)
class WearMaterial:
    """Material and grid constants of seed Table 4-3.

    Attributes:
        density_kgpm3: Wheel steel density rho [kg/m^3].
        hardness_pa: Material hardness H [Pa].
        friction: Friction coefficient mu [-].
        longitudinal_elements: Number of longitudinal elements m [-].
    """

    density_kgpm3: float = DEFAULT_DENSITY_KGPM3
    hardness_pa: float = DEFAULT_HARDNESS_PA
    friction: float = DEFAULT_FRICTION
    longitudinal_elements: int = DEFAULT_LONGITUDINAL_ELEMENTS

    def __post_init__(self) -> None:
        for name in ("density_kgpm3", "hardness_pa", "friction"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(name, value, "a finite number > 0")
            if not math.isfinite(value) or value <= 0:
                raise InputError(name, value, "a finite number > 0")
        m = self.longitudinal_elements
        if isinstance(m, bool) or not isinstance(m, int) or m < 1:
            raise InputError("longitudinal_elements", m, "an integer >= 1")

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], source: str = "<mapping>") -> WearMaterial:
        """Build the material constants from the ``material`` block of a wear mapping.

        Args:
            mapping: The ``wear`` mapping (its ``material`` block is read; absent: defaults).
            source: Where the mapping came from, for error messages.

        Returns:
            The validated constants.

        Raises:
            ConfigError: On an unknown key or a bad value.
        """
        block = mapping.get("material", {})
        if not isinstance(block, Mapping):
            raise ConfigError(source, "material", block, "a mapping")
        known = {f.name for f in fields(cls)}
        for name, value in block.items():
            if name not in known:
                raise ConfigError(source, f"material.{name}", value, f"one of {sorted(known)}")
        try:
            return cls(**dict(block))
        except InputError as exc:
            raise ConfigError(
                source, f"material.{exc.input_name}", exc.value, exc.expected
            ) from exc


@dataclass(frozen=True)
class WearConfig:
    """The wear configuration of one parameter file.

    Attributes:
        parameters: Model constants (Table 4-1).
        material: Material and grid constants (Table 4-3).
    """

    parameters: WearParameters
    material: WearMaterial


def load_wear_config(path: str | Path) -> WearConfig:
    """Read model and material constants from a ROS 2 parameter file (config/wear_models.yaml).

    The file has the form ``<node or /**>: {ros__parameters: {wear: {material: {...},
    brr: {...}, ...}}}``; the first node block holding a ``wear`` mapping is used.

    Args:
        path: The YAML file.

    Returns:
        The validated configuration.

    Raises:
        ConfigError: If the file cannot be read, is not a parameter file or holds bad values.
    """
    source = str(path)
    try:
        document = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(source, "<file>", str(exc), "a readable YAML parameter file") from exc
    if not isinstance(document, Mapping):
        raise ConfigError(source, "<root>", document, "a mapping of node names")
    for node in document.values():
        if isinstance(node, Mapping):
            params = node.get("ros__parameters")
            if isinstance(params, Mapping) and isinstance(params.get("wear"), Mapping):
                wear = params["wear"]
                return WearConfig(
                    WearParameters.from_mapping(wear, source),
                    WearMaterial.from_mapping(wear, source),
                )
    raise ConfigError(source, "ros__parameters.wear", None, "a 'wear' block under a node")


def load_wear_parameters(path: str | Path) -> WearParameters:
    """Read only the model constants of a parameter file (see :func:`load_wear_config`).

    Args:
        path: The YAML file.

    Returns:
        The validated model constants.

    Raises:
        ConfigError: If the file cannot be read or holds bad values.
    """
    return load_wear_config(path).parameters
