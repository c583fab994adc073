"""Node ``contact_wear``: instantaneous wear depth of every contact sample of a wheel.

Subscribes ``polywear_msgs/ContactState`` blocks on ``/polywear/contact`` and publishes, for every
block, a ``polywear_msgs/WearIncrement`` on ``/polywear/wear`` with the same samples: the rolling
angles copied and one wear depth per sample. The physics is the library's:

- local method: :func:`polywear_ros.physics.wear.local.local_wear_depth_batch` (FASTSIM and the
  local
  wear model fused in one parallel kernel over the block);
- global method: the block's creep forces from
  :func:`polywear_ros.physics.contact.fastsim.fastsim_batch_kernel` (batched FASTSIM), then
  :func:`polywear_ros.physics.wear.global_.global_wear_depth` vectorized over the loaded samples.

Kalker's C11, C22, C23 are the block's own (``kalker_c*``); a block whose three ``kalker_c*``
arrays are all empty gets them from
:func:`polywear_ros.physics.contact.kalker.creepage_coefficients`
with the ``poisson_ratio`` parameter. A sample with N = 0 (wheel lifted) has zero wear.

A bad block (array lengths that differ, NaN/inf, negative normal force, a zero semi-axis, Kalker
coefficient or speed under load) is rejected: nothing is published for it, the wheel's status
``polywear/contact_wear/<wheel_id>`` on /diagnostics turns ERROR and the log names the wheel, the
field and the first bad sample. The next good block turns the status OK again.
"""

from __future__ import annotations

import array
import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import numpy.typing as npt
from polywear_msgs.msg import ContactState, WearIncrement

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.io.schemas import CONTACT_WEAR
from polywear_ros.nodes.base import SAMPLE_QOS, PolywearNode, run_node
from polywear_ros.physics.contact.fastsim import fastsim_batch_kernel
from polywear_ros.physics.contact.kalker import creepage_coefficients
from polywear_ros.physics.wear.global_ import global_wear_depth
from polywear_ros.physics.wear.local import local_wear_depth_batch
from polywear_ros.physics.wear.models import check_model
from polywear_ros.physics.wear.parameters import WearParameters, load_wear_parameters

NODE_NAME = "contact_wear"
CONTACT_TOPIC = "/polywear/contact"
WEAR_TOPIC = "/polywear/wear"

FloatArray = npt.NDArray[np.float64]

#: The per-sample fields of ContactState, in message order.
SAMPLE_FIELDS = (
    "rolling_angle_rad",
    "normal_force_n",
    "creepage_longitudinal",
    "creepage_lateral",
    "spin_1pm",
    "semi_axis_a_m",
    "semi_axis_b_m",
    "kalker_c11",
    "kalker_c22",
    "kalker_c23",
)
KALKER_FIELDS = ("kalker_c11", "kalker_c22", "kalker_c23")
#: Fields that must be > 0 where the normal force is > 0.
_POSITIVE_UNDER_LOAD = ("semi_axis_a_m", "semi_axis_b_m", *KALKER_FIELDS)


class BadBlockError(Exception):
    """A ContactState block that cannot be processed.

    Args:
        field: The offending field.
        index: The first bad sample index (None for a scalar field).
        reason: What is wrong, in words.
    """

    def __init__(self, field: str, index: int | None, reason: str) -> None:
        self.field = field
        self.index = index
        self.reason = reason
        where = f"{field}[{index}]" if index is not None else field
        super().__init__(f"{where}: {reason}")


def as_float64(values: Any) -> FloatArray:
    """A float64 array field of a received message as a numpy array (no copy for array.array).

    Args:
        values: The field (``array.array('d')`` when received, a list or array when built).

    Returns:
        1-D float64 array.
    """
    if isinstance(values, array.array) and values.typecode == "d":
        return np.frombuffer(values, dtype=np.float64)
    return np.asarray(values, dtype=np.float64).reshape(-1)


def to_array_d(values: npt.ArrayLike) -> array.array[float]:
    """A float64 numpy array as the ``array.array('d')`` a message's float64[] field takes.

    Args:
        values: The values.

    Returns:
        The array (one copy of the bytes).
    """
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


@dataclass(frozen=True)
class ContactBlock:
    """The arrays of one ContactState block, checked.

    Attributes:
        wheel_id: Wheel id of the block.
        speed_mps: Rolling speed [m/s].
        arrays: Field name -> float64 array of length n (``kalker_c*`` possibly empty).
    """

    wheel_id: str
    speed_mps: float
    arrays: dict[str, FloatArray]

    @property
    def size(self) -> int:
        """Number of samples."""
        return int(self.arrays["rolling_angle_rad"].shape[0])


def _first(mask: npt.NDArray[np.bool_]) -> int | None:
    return int(np.argmax(mask)) if mask.any() else None


def check_block(msg: Any) -> ContactBlock:
    """Convert a ContactState to arrays and reject what the wear computation cannot take.

    Args:
        msg: A ``polywear_msgs/ContactState``.

    Returns:
        The checked block.

    Raises:
        BadBlockError: Naming the field and the first bad sample: arrays of different lengths (the
            three ``kalker_c*`` may all be empty), NaN/inf, a negative normal force, a semi-axis
            or Kalker coefficient <= 0 or a speed <= 0 under load.
    """
    arrays = {name: as_float64(getattr(msg, name)) for name in SAMPLE_FIELDS}
    n = arrays["rolling_angle_rad"].shape[0]
    no_kalker = all(arrays[k].shape[0] == 0 for k in KALKER_FIELDS)
    for name in SAMPLE_FIELDS:
        size = arrays[name].shape[0]
        if size != n and not (no_kalker and name in KALKER_FIELDS):
            raise BadBlockError(name, min(size, n), f"{size} samples, rolling_angle_rad has {n}")
    bad: list[tuple[int, str]] = []
    for name in SAMPLE_FIELDS:
        k = _first(~np.isfinite(arrays[name]))
        if k is not None:
            bad.append((k, name))
    if bad:
        k, name = min(bad, key=lambda item: item[0])
        raise BadBlockError(name, k, f"{arrays[name][k]!r} is not a finite number")
    speed = float(msg.speed_mps)
    if not np.isfinite(speed):
        raise BadBlockError("speed_mps", None, f"{speed!r} is not a finite number")
    force = arrays["normal_force_n"]
    k = _first(force < 0.0)
    if k is not None:
        raise BadBlockError("normal_force_n", k, f"{force[k]!r} N is negative (expected >= 0 N)")
    loaded = force > 0.0
    if loaded.any() and speed <= 0.0:
        raise BadBlockError("speed_mps", None, f"{speed!r} m/s (expected > 0 under load)")
    bad = []
    for name in _POSITIVE_UNDER_LOAD:
        if arrays[name].shape[0] == 0:
            continue
        k = _first(loaded & (arrays[name] <= 0.0))
        if k is not None:
            bad.append((k, name))
    if bad:
        k, name = min(bad, key=lambda item: item[0])
        raise BadBlockError(name, k, f"{arrays[name][k]!r} (expected > 0 where normal_force_n > 0)")
    return ContactBlock(wheel_id=str(msg.wheel_id), speed_mps=speed, arrays=arrays)


class WearCalculator:
    """The wear depth of checked blocks with the node's parameters (library calls only).

    Args:
        params: The validated parameters of :data:`polywear_ros.io.schemas.CONTACT_WEAR`.

    Raises:
        ConfigError: A model/method pair the seed does not define (BRR local, KTH global) or a
            bad wear constants file.
    """

    def __init__(self, params: dict[str, Any]) -> None:
        self.params = params
        try:
            self.model = check_model(params["model"], params["method"])
        except InputError as exc:
            raise ConfigError("<ros parameters>", "model", params["model"], exc.expected) from exc
        self.method: str = params["method"]
        self.label = f"{self.model}/{self.method}"
        self.constants = (
            load_wear_parameters(params["wear_constants_file"])
            if params["wear_constants_file"]
            else WearParameters()
        )
        self._depth: Callable[[ContactBlock, list[FloatArray]], FloatArray] = (
            self._local if self.method == "local" else self._global
        )

    def kalker(self, block: ContactBlock) -> list[FloatArray]:
        """C11, C22, C23 of a block: its own, or from the Poisson ratio where loaded."""
        arrays = block.arrays
        if arrays["kalker_c11"].shape[0] == block.size:
            return [np.ascontiguousarray(arrays[k]) for k in KALKER_FIELDS]
        coeffs = [np.ones(block.size) for _ in KALKER_FIELDS]
        loaded = arrays["normal_force_n"] > 0.0
        if loaded.any():
            values = creepage_coefficients(
                arrays["semi_axis_a_m"][loaded],
                arrays["semi_axis_b_m"][loaded],
                self.params["poisson_ratio"],
            )
            for target, value in zip(coeffs, values, strict=True):
                target[loaded] = value
        return coeffs

    def depth(self, block: ContactBlock) -> FloatArray:
        """Wear depth [m] of every sample of a checked block.

        Raises:
            InputError: The library refused the block (named input and range).
        """
        if block.size == 0:
            return np.zeros(0)
        return self._depth(block, self.kalker(block))

    def _local(self, block: ContactBlock, coeffs: list[FloatArray]) -> FloatArray:
        p, arrays = self.params, block.arrays
        return local_wear_depth_batch(
            arrays["semi_axis_a_m"],
            arrays["semi_axis_b_m"],
            arrays["normal_force_n"],
            arrays["creepage_longitudinal"],
            arrays["creepage_lateral"],
            arrays["spin_1pm"],
            self.model,
            block.speed_mps,
            friction=p["friction"],
            shear_modulus_pa=p["shear_modulus_pa"],
            c11=coeffs[0],
            c22=coeffs[1],
            c23=coeffs[2],
            density_kgpm3=p["density_kgpm3"],
            hardness_pa=p["hardness_pa"],
            nx=p["nx"],
            ny=p["ny"],
            bound=p["bound"],
            method=p["local_method"],
            handling=p["handling"],
            element_length=p["element_length"],
            parameters=self.constants,
            regimes=p["regimes"],
        )

    def _global(self, block: ContactBlock, coeffs: list[FloatArray]) -> FloatArray:
        p, arrays = self.params, block.arrays
        n = block.size
        a = np.ascontiguousarray(arrays["semi_axis_a_m"])
        b = np.ascontiguousarray(arrays["semi_axis_b_m"])
        force = np.ascontiguousarray(arrays["normal_force_n"])
        cx = np.ascontiguousarray(arrays["creepage_longitudinal"])
        cy = np.ascontiguousarray(arrays["creepage_lateral"])
        phi = np.ascontiguousarray(arrays["spin_1pm"])
        fx, fy, mz = np.zeros(n), np.zeros(n), np.zeros(n)
        fastsim_batch_kernel(
            a, b, force, cx, cy, phi, float(p["friction"]), float(p["shear_modulus_pa"]),
            coeffs[0], coeffs[1], coeffs[2], int(p["nx"]), int(p["ny"]),
            p["bound"] == "elliptic", min(n, 4 * numba.get_num_threads()), fx, fy, mz,
        )  # fmt: skip
        depth = np.zeros(n)
        loaded = force > 0.0
        if loaded.any():
            one = functools.partial(
                global_wear_depth,
                self.model,
                density_kgpm3=p["density_kgpm3"],
                parameters=self.constants,
                regimes=p["regimes"],
            )
            depth[loaded] = np.vectorize(one, otypes=[np.float64])(
                fx[loaded],
                fy[loaded],
                mz[loaded],
                cx[loaded],
                cy[loaded],
                phi[loaded],
                a[loaded],
                b[loaded],
                block.speed_mps,
            )
        return depth


def _warm_up_message() -> Any:
    """A one-sample block (Table 4-3's contact) that compiles the numba kernels at start-up."""
    msg = ContactState()
    msg.wheel_id = "warm-up"
    msg.speed_mps = 50.0 / 3.6
    msg.rolling_angle_rad = [0.0]
    msg.normal_force_n = [122.0e3]
    msg.creepage_longitudinal = [1.5e-3]
    msg.creepage_lateral = [0.5e-3]
    msg.spin_1pm = [0.08]
    msg.semi_axis_a_m = [0.0086]
    msg.semi_axis_b_m = [0.0066]
    return msg


class ContactWearNode(PolywearNode):
    """ContactState -> WearIncrement (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, CONTACT_WEAR)
        self.calculator = WearCalculator(self.params)
        self.calculator.depth(check_block(_warm_up_message()))  # numba compile before ready
        self.blocks: dict[str, int] = {}
        self.samples: dict[str, int] = {}
        self.rejected: dict[str, int] = {}
        self.publisher = self.create_publisher(WearIncrement, WEAR_TOPIC, SAMPLE_QOS)
        self.subscription = self.create_subscription(
            ContactState, CONTACT_TOPIC, self._on_contact, SAMPLE_QOS
        )
        p = self.params
        self.get_logger().info(
            f"wear model {self.calculator.label} (nx={p['nx']}, ny={p['ny']}, "
            f"mu={p['friction']:g}, bound={p['bound']}); subscribed to {CONTACT_TOPIC}, "
            f"publishing {WEAR_TOPIC}"
        )

    def _status(self, wheel: str) -> str:
        return f"polywear/{NODE_NAME}/{wheel}"

    def _on_contact(self, msg: Any) -> None:
        wheel = str(msg.wheel_id) or "<no wheel_id>"
        try:
            block = check_block(msg)
            depth = self.calculator.depth(block)
        except (BadBlockError, InputError) as exc:
            self._reject(wheel, exc)
            return
        out = WearIncrement()
        out.header = msg.header
        out.wheel_id = msg.wheel_id
        out.wear_model = self.calculator.label
        out.rolling_angle_rad = to_array_d(block.arrays["rolling_angle_rad"])
        out.wear_depth_m = to_array_d(depth)
        self.publisher.publish(out)
        self.blocks[wheel] = self.blocks.get(wheel, 0) + 1
        self.samples[wheel] = self.samples.get(wheel, 0) + block.size
        self.health.update(
            self._status(wheel),
            0,
            "blocks processed",
            blocks_processed=self.blocks[wheel],
            samples=self.samples[wheel],
            blocks_rejected=self.rejected.get(wheel, 0),
            wear_model=self.calculator.label,
        )

    def _reject(self, wheel: str, exc: Exception) -> None:
        self.rejected[wheel] = self.rejected.get(wheel, 0) + 1
        if isinstance(exc, BadBlockError):
            where = f"field {exc.field}" + (
                f", first bad sample {exc.index}" if exc.index is not None else ""
            )
            text = f"block rejected: {where}: {exc.reason}"
        else:
            text = f"block rejected: {exc}"
        self.get_logger().error(f"wheel {wheel}: {text}")
        self.health.update(
            self._status(wheel),
            2,
            text,
            blocks_processed=self.blocks.get(wheel, 0),
            samples=self.samples.get(wheel, 0),
            blocks_rejected=self.rejected[wheel],
            wear_model=self.calculator.label,
        )


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run polywear_ros contact_wear``."""
    return run_node(ContactWearNode, NODE_NAME, CONTACT_WEAR, argv)


if __name__ == "__main__":
    raise SystemExit(main())
