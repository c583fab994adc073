"""Node ``contact_wear``: instantaneous wear depth of every contact sample of a wheel.

Subscribes ``polywear_msgs/ContactState`` blocks on ``/polywear/contact`` and publishes, for every
block, a ``polywear_msgs/WearIncrement`` on ``/polywear/wear`` with the same samples: the rolling
angles copied and one wear depth per sample. The physics is the library's
:func:`polywear_ros.physics.wear.block.block_wear_depth` (local method: FASTSIM and the local wear
model fused in one parallel kernel; global method: batched FASTSIM forces, then the global wear
depth per loaded sample). Kalker's C11, C22, C23 are the block's own (``kalker_c*``); a block
whose three ``kalker_c*`` arrays are all empty gets them from the ``poisson_ratio`` parameter. A
sample with N = 0 (wheel lifted) has zero wear.

A bad block (array lengths that differ, NaN/inf, negative normal force, a zero semi-axis, Kalker
coefficient or speed under load; :func:`polywear_ros.physics.wear.block.check_contact_block`) is
rejected: nothing is published for it, the wheel's status ``<node>: wheel <wheel_id>`` on
/diagnostics turns ERROR and the log names the wheel, the field and the first bad sample. The
next good block turns the status OK again. Topic names are relative to the node's namespace;
a WearIncrement carries its ContactState's header (the stamp of the data).
"""

from __future__ import annotations

from typing import Any

from polywear_msgs.msg import ContactState, WearIncrement

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.io.schemas import CONTACT_WEAR
from polywear_ros.nodes.base import SAMPLE_QOS, PolywearNode, run_node
from polywear_ros.nodes.messages import contact_block, wear_increment_message
from polywear_ros.physics.wear.block import BadBlockError, BlockWearOptions, block_wear_depth
from polywear_ros.physics.wear.parameters import WearParameters, load_wear_parameters

NODE_NAME = "contact_wear"
#: Relative to the node's namespace (D32).
CONTACT_TOPIC = "polywear/contact"
WEAR_TOPIC = "polywear/wear"

#: The node's parameters that are wear options of the same name.
_OPTION_PARAMS = (
    "model",
    "method",
    "friction",
    "shear_modulus_pa",
    "poisson_ratio",
    "density_kgpm3",
    "hardness_pa",
    "nx",
    "ny",
    "bound",
    "local_method",
    "handling",
    "element_length",
    "regimes",
)


def wear_options(params: dict[str, Any]) -> BlockWearOptions:
    """The wear options of the node's validated parameters (constants file read).

    Raises:
        ConfigError: A model/method pair the seed does not define (BRR local, KTH global) or a
            bad wear constants file.
    """
    constants = (
        load_wear_parameters(params["wear_constants_file"])
        if params["wear_constants_file"]
        else WearParameters()
    )
    try:
        return BlockWearOptions(
            **{name: params[name] for name in _OPTION_PARAMS}, parameters=constants
        )
    except InputError as exc:
        raise ConfigError("<ros parameters>", "model", params["model"], exc.expected) from exc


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

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, CONTACT_WEAR, **kwargs)
        self.options = wear_options(self.params)
        block_wear_depth(contact_block(_warm_up_message()), self.options)  # numba before ready
        self.blocks: dict[str, int] = {}
        self.samples: dict[str, int] = {}
        self.rejected: dict[str, int] = {}
        self.publisher = self.create_publisher(WearIncrement, WEAR_TOPIC, SAMPLE_QOS)
        self.subscription = self.create_subscription(
            ContactState, CONTACT_TOPIC, self._on_contact, SAMPLE_QOS
        )
        p = self.params
        self.get_logger().info(
            f"wear model {self.options.label} (nx={p['nx']}, ny={p['ny']}, "
            f"mu={p['friction']:g}, bound={p['bound']}); subscribed to "
            f"{self.subscription.topic_name}, publishing {self.publisher.topic_name}"
        )

    def _status(self, wheel: str) -> str:
        return f"wheel {wheel}"

    def _on_contact(self, msg: Any) -> None:
        wheel = str(msg.wheel_id) or "<no wheel_id>"
        try:
            block = contact_block(msg)
            depth = block_wear_depth(block, self.options)
        except (BadBlockError, InputError) as exc:
            self._reject(wheel, exc)
            return
        self.publisher.publish(
            wear_increment_message(
                msg.header, msg.wheel_id, self.options.label, block.rolling_angle_rad, depth
            )
        )
        self.blocks[wheel] = self.blocks.get(wheel, 0) + 1
        self.samples[wheel] = self.samples.get(wheel, 0) + block.size
        self.health.update(
            self._status(wheel),
            0,
            "blocks processed",
            part=wheel,
            blocks_processed=self.blocks[wheel],
            samples=self.samples[wheel],
            blocks_rejected=self.rejected.get(wheel, 0),
            wear_model=self.options.label,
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
            part=wheel,
            blocks_processed=self.blocks.get(wheel, 0),
            samples=self.samples.get(wheel, 0),
            blocks_rejected=self.rejected[wheel],
            wear_model=self.options.label,
        )


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run polywear_ros contact_wear``."""
    return run_node(ContactWearNode, NODE_NAME, CONTACT_WEAR, argv)


if __name__ == "__main__":
    raise SystemExit(main())
