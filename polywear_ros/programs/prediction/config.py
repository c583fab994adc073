"""Prediction scenario files: :class:`PredictConfig` and :func:`load_predict_config`.

A scenario (config/predict_table3_1.yaml) names the dynamics parameter file, the initial OOR and
the loop settings; :func:`polywear_ros.programs.prediction.predict.predict` runs it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.physics.oor.profile import GRID_SIZE, load_oor_csv
from polywear_ros.programs.prediction.operating import OperatingProfile, operating_from_mapping
from polywear_ros.programs.prediction.plans import TrackSpec, track_from_mapping
from polywear_ros.programs.prediction.wear_run import WearSettings

__all__ = ["PredictConfig", "load_predict_config"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class PredictConfig:
    """A prediction scenario (:func:`load_predict_config`; config/predict_table3_1.yaml).

    Attributes:
        model_config: Dynamics parameter file.
        initial_oor_file: CSV of the initial OOR (None: round wheels).
        initial_oor_options: Keyword arguments of
        :func:`polywear_ros.physics.oor.profile.load_oor_csv`.
        initial_oor_scale: Factor on the initial OOR (seed 3.3.7: 0.01).
        iterations: Number of iterations.
        speed_mps: Speed, scalar or per iteration (m/s).
        amplification: k, scalar or per iteration.
        track: Track of every iteration (or per iteration).
        revolutions_per_iteration: Revolutions per iteration.
        max_order: Orders above are filtered.
        settling_s: Lead-in per iteration (s).
        wear: Wear settings.
        output_rate_hz: Output rate (Hz).
        dt_s: Integration step (s).
        operating: Operating profile (speed profile, resistance, route, radius reduction,
            hardness variation; docs/decisions.md D52), or None: the constant-speed loop.
        source: Where the config came from.
    """

    model_config: str
    initial_oor_file: str | None = None
    initial_oor_options: Mapping[str, Any] = field(default_factory=dict)
    initial_oor_scale: float = 1.0
    iterations: int = 10
    speed_mps: float | tuple[float, ...] = 70.0 / 3.6
    amplification: float | tuple[float, ...] = 1e6
    track: TrackSpec | tuple[TrackSpec, ...] = TrackSpec()  # noqa: RUF009 - frozen
    revolutions_per_iteration: int = 5
    max_order: int = 40
    settling_s: float = 0.3
    wear: WearSettings = WearSettings()  # noqa: RUF009 - frozen
    output_rate_hz: float = 5000.0
    dt_s: float = 1e-4
    operating: OperatingProfile | None = None
    source: str = "<dict>"

    def initial_profile(self) -> FloatArray:
        """The initial OOR (m) on the 4096 grid."""
        if self.initial_oor_file is None:
            return np.zeros(GRID_SIZE)
        return self.initial_oor_scale * load_oor_csv(
            self.initial_oor_file, **dict(self.initial_oor_options)
        )


_CONFIG_KEYS = {
    "model_config",
    "initial_oor",
    "iterations",
    "speed_mps",
    "amplification",
    "track",
    "revolutions_per_iteration",
    "max_order",
    "settling_s",
    "wear",
    "output_rate_hz",
    "dt_s",
    "operating",
}


def load_predict_config(path: str | Path, base_dir: str | Path | None = None) -> PredictConfig:
    """Read a prediction scenario YAML (see config/predict_table3_1.yaml for the fields).

    Relative file names are taken relative to ``base_dir`` (default: the current directory,
    then the config file's parent's parent, i.e. the repository for config/ files).

    Args:
        path: The YAML file.
        base_dir: Folder for relative paths.

    Returns:
        The :class:`PredictConfig`.

    Raises:
        ConfigError: Unreadable file, unknown key or a bad value.
    """
    import yaml  # noqa: PLC0415

    source = str(path)
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(source, "<file>", source, f"a readable file ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", "unparsable YAML", f"valid YAML ({exc})") from exc
    if not isinstance(doc, Mapping):
        raise ConfigError(source, "<top level>", type(doc).__name__, "a mapping")
    doc = doc.get("predict", doc)
    unknown = sorted(set(doc) - _CONFIG_KEYS)
    if unknown:
        raise ConfigError(source, unknown[0], doc[unknown[0]], f"one of {sorted(_CONFIG_KEYS)}")

    def resolve(name: str) -> str:
        p = Path(name)
        if p.is_absolute():
            return str(p)
        bases = [Path(base_dir)] if base_dir else [Path.cwd(), Path(path).resolve().parent.parent]
        for base in bases:
            if (base / p).exists():
                return str(base / p)
        raise ConfigError(
            source,
            "file",
            name,
            "an existing file (relative to the working directory or the repository)",
        )

    try:
        if "model_config" not in doc:
            raise ConfigError(source, "model_config", None, "the dynamics parameter file")
        cfg = PredictConfig(model_config=resolve(str(doc["model_config"])), source=source)
        oor = doc.get("initial_oor")
        if oor is not None:
            if not isinstance(oor, Mapping) or "file" not in oor:
                raise ConfigError(source, "initial_oor", oor, "a mapping with 'file' and options")
            opts = {k: v for k, v in oor.items() if k not in ("file", "scale")}
            cfg = replace(
                cfg,
                initial_oor_file=resolve(str(oor["file"])),
                initial_oor_options=opts,
                initial_oor_scale=float(oor.get("scale", 1.0)),
            )
        ints = ("iterations", "revolutions_per_iteration", "max_order")
        simple: dict[str, Any] = {k: doc[k] for k in ints if k in doc}
        reals = ("settling_s", "output_rate_hz", "dt_s")
        floats: dict[str, Any] = {k: float(doc[k]) for k in reals if k in doc}
        lists: dict[str, Any] = {}
        for k in ("speed_mps", "amplification"):
            if k in doc:
                v = doc[k]
                lists[k] = tuple(float(x) for x in v) if isinstance(v, list) else float(v)
        cfg = replace(cfg, **simple, **floats, **lists)
        if "track" in doc:
            t = doc["track"]
            track: TrackSpec | tuple[TrackSpec, ...]
            if isinstance(t, list):
                track = tuple(track_from_mapping(x, f"track[{i}]") for i, x in enumerate(t))
            elif isinstance(t, Mapping):
                track = track_from_mapping(t, "track")
            else:
                raise ConfigError(source, "track", t, "a mapping or a list of mappings")
            cfg = replace(cfg, track=track)
        if "wear" in doc:
            w = doc["wear"]
            if not isinstance(w, Mapping):
                raise ConfigError(source, "wear", w, "a mapping of WearSettings fields")
            bad = sorted(set(w) - set(WearSettings.__dataclass_fields__))
            if bad:
                raise ConfigError(
                    source,
                    f"wear.{bad[0]}",
                    w[bad[0]],
                    f"one of {sorted(WearSettings.__dataclass_fields__)}",
                )
            cfg = replace(cfg, wear=WearSettings(**w))
        if doc.get("operating") is not None:
            cfg = replace(cfg, operating=operating_from_mapping(doc["operating"], source=source))
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(source, exc.input_name, exc.value, exc.expected) from exc
    except (TypeError, ValueError) as exc:
        raise ConfigError(source, "<value>", str(exc), "values of the documented types") from exc
    return cfg
