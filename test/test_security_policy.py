"""The SROS2 policy file security/policy.xml against the suite's nodes (issue 15 item 6, D51).

The policy cannot be exercised here (the PyPI wheels' Fast DDS has no security plugins), so its
structure is checked: it is the sros2 policy format (``policy version="0.2.0"``, ``enclaves``,
``enclave path``, ``profiles/profile ns node``, ALLOW rules only, no wildcard); every node of
launch/demo.launch.yaml and launch/bag_roundtrip.launch.yaml has its enclave
``/polywear/<node>``, and the enclave allows exactly what the node uses: the topics of the
publishers and subscriptions the node creates when it is built with its launch file's
arguments (rclpy's own lists, an independent source; bag_record's are its ``topics``, which it
subscribes once their publishers appear), ``/rosout`` (rcl's log publisher, not in
those lists) and the node's parameter services; nothing else, and no enclave for anything else.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
from ros_graph import Graph

from polywear_ros.cli.launch_file import load_launch_file
from polywear_ros.core.paths import REPO_ROOT

POLICY = REPO_ROOT / "security" / "policy.xml"
SUITES = {
    "demo.launch.yaml": {},
    "bag_roundtrip.launch.yaml": {"output": "a folder under tmp_path (never written)"},
}


def _policy() -> dict[str, dict[str, set[str]]]:
    """Enclave path -> {"node", "publish", "subscribe", "reply"} sets, with the format checked."""
    root = ET.parse(POLICY).getroot()
    assert root.tag == "policy"
    assert root.get("version") == "0.2.0"
    assert [c.tag for c in root] == ["enclaves"]
    out: dict[str, dict[str, set[str]]] = {}
    for enclave in root.find("enclaves") or []:
        assert enclave.tag == "enclave"
        path = enclave.get("path", "")
        assert path not in out, f"enclave {path} twice"
        profiles = enclave.findall("profiles/profile")
        assert len(profiles) == 1, path
        profile = profiles[0]
        rules: dict[str, set[str]] = {
            "node": {f"{profile.get('ns')}:{profile.get('node')}"},
            "publish": set(),
            "subscribe": set(),
            "reply": set(),
        }
        for group in profile:
            assert group.tag in ("topics", "services"), group.tag
            for kind, value in group.attrib.items():
                assert value == "ALLOW", f"{path}: {kind}={value} (only ALLOW rules)"
                names = [e.text or "" for e in group]
                assert all("*" not in n and n.startswith("/") for n in names), names
                rules[kind] |= set(names)
        out[path] = rules
    return out


def _factories() -> dict[str, Any]:
    from polywear_ros.nodes.bag_record import BagRecordNode
    from polywear_ros.nodes.bag_replay import BagReplayNode
    from polywear_ros.nodes.monitor import MonitorNode
    from polywear_ros.nodes.oor_estimator import create_node
    from polywear_ros.nodes.vehicle_dynamics import VehicleDynamicsNode

    return {
        "bag_record": BagRecordNode,
        "bag_replay": BagReplayNode,
        "monitor": MonitorNode,
        "oor_estimator": create_node,
        "vehicle_dynamics": VehicleDynamicsNode,
    }


def _used(spec: Any, graph: Graph) -> dict[str, set[str]]:
    """What a node of a launch plan creates, built in-process with the plan's ROS arguments."""
    # oor_estimator picks its class from the mode before it is built (the demo's: measured)
    extra = {"mode": "measured"} if spec.executable == "oor_estimator" else {}
    node = graph.add(_factories()[spec.executable], *spec.ros_args, **extra)
    used = {
        "node": {f"{node.get_namespace()}:{node.get_name()}"},
        "publish": {p.topic_name for p in node.publishers} | {"/rosout"},
        "subscribe": {s.topic_name for s in node.subscriptions},
        "reply": {"/" + s.srv_name.lstrip("/") for s in node.services},
    }
    if spec.executable == "bag_record":
        # it subscribes a topic once a publisher shows its type: the topics it is given
        used["subscribe"] |= {node.resolve_topic_name(t) for t in node.params["topics"]}
    graph.nodes.remove(node)
    graph.executor.remove_node(node)
    node.on_shutdown()
    node.destroy_node()
    return used


@pytest.fixture(scope="module")
def suite_nodes(ros_env: dict[str, str], tmp_path_factory: Any) -> dict[str, dict[str, set[str]]]:
    graph = Graph()
    out: dict[str, dict[str, set[str]]] = {}
    try:
        for suite, given in SUITES.items():
            args = {k: str(tmp_path_factory.mktemp("rec") / "bag") for k in given}
            for spec in load_launch_file(REPO_ROOT / "launch" / suite, args).nodes:
                used = _used(spec, graph)
                if spec.name in out:  # bag_replay is in both suites: the union
                    used = {k: v | out[spec.name][k] for k, v in used.items()}
                out[spec.name] = used
    finally:
        graph.close()
    return out


def test_policy_is_the_sros2_format_with_an_enclave_per_suite_node(
    suite_nodes: dict[str, dict[str, set[str]]],
) -> None:
    policy = _policy()
    assert set(policy) == {f"/polywear/{name}" for name in suite_nodes}


def test_each_enclave_allows_exactly_what_its_node_uses(
    suite_nodes: dict[str, dict[str, set[str]]],
) -> None:
    policy = _policy()
    for name, used in suite_nodes.items():
        allowed = policy[f"/polywear/{name}"]
        for kind in ("node", "publish", "subscribe", "reply"):
            assert allowed[kind] == used[kind], (name, kind, allowed[kind] ^ used[kind])


def test_only_the_monitor_may_publish_alerts_and_only_the_estimator_profiles() -> None:
    policy = _policy()
    publishers = {
        topic: sorted(p for p, r in policy.items() if topic in r["publish"])
        for topic in ("/polywear/alerts", "/polywear/oor/estimated")
    }
    assert publishers == {
        "/polywear/alerts": ["/polywear/monitor"],
        "/polywear/oor/estimated": ["/polywear/oor_estimator"],
    }


def test_the_policy_file_is_shipped(tmp_path: Path) -> None:
    # in the repository, beside the launch files it covers
    assert POLICY.is_file()
    assert all((REPO_ROOT / "launch" / suite).is_file() for suite in SUITES)
