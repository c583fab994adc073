"""``polywear calibrate <bag> [--model M] -o calibrated.yaml``: FRF calibration of a bag (D40).

Reads every ``/polywear/axlebox/measured`` block of the bag (speed from each block's
``speed_mps``, else the latest ``/polywear/vehicle/speed`` TwistStamped), keeps the axle-box
channels (``axle<N>_<left|right>_z``), fits the model's track-induced axle-box PSD to the
measured one (:func:`~polywear_ros.programs.monitoring.calibrate.calibrate_frf`; the rail
roughness shape is the ISO 3095 limit, its level is identified) and writes

- ``calibrated.yaml``: the model file (format of config/locomotive.yaml, loadable by
  ``load_model`` and usable as the monitor's ``model_config``) with the identified values and
  a comment header with their 1-sigma, the roughness level, the band and the misfit;
- ``calibrated.yaml.calibration.json``: the same as data (values, 1-sigma, nominal values,
  covariance, evidence);
- ``calibrated.png`` (``--figure``): measured PSD against the nominal and calibrated models.

The recording must be at a nearly constant speed (spread <= 5 % of the mean).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import yaml

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.core.paths import share_dir
from polywear_ros.io.bags import open_bag
from polywear_ros.io.typestore import TWIST_STAMPED_TYPE, decode_axlebox, deserialize
from polywear_ros.programs.monitoring.channels import default_wheel_of_channel

__all__ = ["read_axlebox_record", "run"]

MEASURED_TOPIC = "/polywear/axlebox/measured"
SPEED_TOPIC = "/polywear/vehicle/speed"
MAX_SPEED_SPREAD = 0.05


def read_axlebox_record(bag: str | Path) -> tuple[list[str], np.ndarray, float, np.ndarray]:
    """The axle-box channels of a bag, concatenated.

    Args:
        bag: The bag.

    Returns:
        (wheel ids, data (channels, samples) m/s^2, sample rate Hz, speed per block m/s).

    Raises:
        BagError: The bag cannot be read.
        InputError: No measured topic, no axle-box channel, changing channels or rate, no speed.
    """
    blocks: list[np.ndarray] = []
    speeds: list[float] = []
    channels: tuple[str, ...] | None = None
    rate = math.nan
    with open_bag(bag) as reader:
        topics = reader.topics
        if MEASURED_TOPIC not in topics:
            raise InputError(f"{bag}: topics", sorted(topics), f"a {MEASURED_TOPIC} topic")
        wanted = [MEASURED_TOPIC]
        if topics.get(SPEED_TOPIC) == TWIST_STAMPED_TYPE:
            wanted.append(SPEED_TOPIC)
        speed = math.nan
        for topic, _, _, raw in reader.messages(wanted):
            if topic == SPEED_TOPIC:
                speed = float(deserialize(raw, TWIST_STAMPED_TYPE).twist.linear.x)
                continue
            block = decode_axlebox(raw)
            if channels is None:
                channels, rate = tuple(block.channels), float(block.sample_rate_hz)
            elif tuple(block.channels) != channels or float(block.sample_rate_hz) != rate:
                raise InputError(
                    f"{bag}: {MEASURED_TOPIC}",
                    f"channels/rate changing at block {len(blocks)}",
                    "the same channels and sample rate in every block",
                )
            blocks.append(np.asarray(block.data, dtype=np.float64))
            speeds.append(block.speed_mps if math.isfinite(block.speed_mps) else speed)
    if not blocks or channels is None:
        raise InputError(f"{bag}: {MEASURED_TOPIC}", 0, "at least one block")
    keep = [(i, w) for i, c in enumerate(channels) if (w := default_wheel_of_channel(c))]
    if not keep:
        raise InputError(f"{bag}: channels", list(channels), "axle<N>_<left|right>_z channels")
    data = np.concatenate(blocks, axis=1)[[i for i, _ in keep]]
    v = np.asarray(speeds, dtype=np.float64)
    if not np.all(np.isfinite(v)):
        raise InputError(f"{bag}: speed", "NaN", "a block speed_mps or a /polywear/vehicle/speed")
    return [w for _, w in keep], data, rate, v


def run(
    bag: str,
    *,
    model: str,
    output: str,
    figure: str | None = None,
    out: TextIO | None = None,
) -> int:
    """The ``calibrate`` subcommand (errors propagate as PolywearError: exit 2 in the CLI).

    Args:
        bag: The bag.
        model: Nominal model file (absolute, relative, else in the package share folder).
        output: Calibrated model YAML to write.
        figure: Fit figure PNG (default: the output with ``.png``).
        out: Output stream (stdout).

    Returns:
        0.
    """
    from polywear_ros.physics.dynamics import load_model
    from polywear_ros.physics.excitation.roughness import iso3095_spectrum
    from polywear_ros.programs.monitoring.calibrate import (
        calibrate_frf,
        plot_calibration,
        write_calibrated_model,
    )
    from polywear_ros.programs.monitoring.config import resolve_path

    out = out or sys.stdout
    model_path = Path(resolve_path(model, share_dir()))
    if not model_path.is_file():
        raise ConfigError(model, "--model", model, "an existing model parameter file")
    document: Any = yaml.safe_load(model_path.read_text(encoding="utf-8"))
    nominal = load_model(model_path)
    wheels, data, rate, speeds = read_axlebox_record(bag)
    mean_v = float(np.mean(speeds))
    if not mean_v > 0.5:
        raise InputError(f"{bag}: speed", f"{mean_v:.3g} m/s", "a moving vehicle (> 0.5 m/s)")
    spread = float((speeds.max() - speeds.min()) / mean_v)
    if spread > MAX_SPEED_SPREAD:
        raise InputError(
            f"{bag}: speed",
            f"{speeds.min() * 3.6:.1f}-{speeds.max() * 3.6:.1f} km/h",
            f"a constant-speed recording (spread <= {MAX_SPEED_SPREAD:.0%} of the mean)",
        )
    ends = nominal.axle_end_ids()
    unknown = [w for w in wheels if w not in ends]
    if unknown:
        raise InputError(f"{bag}: channels", unknown, "wheels of the model: " + ", ".join(ends))
    result = calibrate_frf(data, rate, mean_v, wheels, nominal, spectrum=iso3095_spectrum(0.0))
    path = write_calibrated_model(output, document, result, source=str(model_path))
    fig = plot_calibration(result, figure or Path(output).with_suffix(".png"))
    for p in result.parameters:
        print(
            f"{p.name}: {p.value:.5g} +- {p.std:.3g} (1-sigma; nominal {p.nominal:.5g}, "
            f"{p.value / p.nominal - 1.0:+.1%})",
            file=out,
        )
    print(
        f"rail roughness: ISO 3095 {result.roughness_offset.value:+.2f} +- "
        f"{result.roughness_offset.std:.2f} dB; speed {mean_v * 3.6:.1f} km/h; band "
        f"{result.band_hz[0]:.0f}-{result.band_hz[1]:.0f} Hz; RMS misfit "
        f"{result.rms_misfit_db[0]:.2f} -> {result.rms_misfit_db[1]:.2f} dB; "
        f"{result.seconds:.1f} s",
        file=out,
    )
    print(f"wrote {path}, {path}.calibration.json, {fig}", file=out)
    return 0
