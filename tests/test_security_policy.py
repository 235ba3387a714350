"""The SROS2 policy (pitch_analysis/config/pitch_sim.policy.xml, docs/security.md) against the
running nodes over real DDS: every topic and service a node uses is granted to its enclave (under
ROS_SECURITY_STRATEGY=Enforce a missing grant stops it), and nothing but the project's names and
what every rclpy node needs is granted."""
import os
import pathlib
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import pytest

from conftest import RosGraph, analysis_node
from ament_index_python.packages import get_package_share_directory
from pitch_model.node.model_node import PitchModelNode
from pitch_optimizer.node.optimizer_node import PitchOptimizerNode

POLICY = pathlib.Path(__file__).resolve().parents[1] / "ros_ws/src/pitch_analysis/config/pitch_sim.policy.xml"
EVERY_NODE = {"/rosout", "/parameter_events", "~/describe_parameters", "~/get_parameter_types", "~/get_parameters",
              "~/list_parameters", "~/set_parameters", "~/set_parameters_atomically", "~/get_type_description"}
PROJECT = ("/pitch/", "/solve_case", "/pitch_model/")


def grants() -> dict[str, dict[tuple[str, str], set[str]]]:
    """node -> (kind, permission) -> names, ``~`` expanded to the node's own namespace."""
    out = {}
    for profile in ET.parse(POLICY).getroot().iter("profile"):
        node, table = profile.get("node"), {}
        for group in profile:
            kind = group.tag[:-1]                                   # topic or service
            for permission in ("publish", "subscribe", "reply", "request"):
                if group.get(permission) == "ALLOW":
                    names = {e.text.replace("~", f"/{node}", 1) for e in group}
                    table.setdefault((kind, permission), set()).update(names)
        out[node] = table
    return out


def test_the_policy_names_one_enclave_per_node_under_pitch_sim_and_only_the_projects_names():
    installed = pathlib.Path(get_package_share_directory("pitch_analysis")) / "config" / POLICY.name
    assert installed.read_bytes() == POLICY.read_bytes()       # ros2 launch users find it in the share directory
    root = ET.parse(POLICY).getroot()
    assert root.tag == "policy" and root.get("version") == "0.2.0"
    enclaves = {e.get("path"): [p.get("node") for p in e.iter("profile")] for e in root.iter("enclave")}
    assert enclaves == {f"/pitch_sim/{n}": [n] for n in ("pitch_model", "pitch_optimizer", "pitch_analysis", "pitch_solve_client")}
    for node, table in grants().items():
        every = {n.replace("~", f"/{node}", 1) for n in EVERY_NODE}
        extra = {n for names in table.values() for n in names if n not in every and not n.startswith(PROJECT)}
        assert not extra, (node, extra)


@pytest.fixture(scope="module")
def nodes():
    g = RosGraph(lambda context: PitchModelNode(context=context), lambda context: PitchOptimizerNode(context=context),
                 analysis_node(write_outputs=False))
    yield g
    g.close()


@pytest.mark.parametrize("node", ["pitch_model", "pitch_optimizer", "pitch_analysis"])
def test_every_topic_and_service_a_running_node_uses_is_granted_to_its_enclave(nodes, node):
    table, client = grants()[node], nodes.client
    queries = {("topic", "publish"): client.get_publisher_names_and_types_by_node,
               ("topic", "subscribe"): client.get_subscriber_names_and_types_by_node,
               ("service", "reply"): client.get_service_names_and_types_by_node,
               ("service", "request"): client.get_client_names_and_types_by_node}
    deadline, used = time.time() + 10, {}
    while time.time() < deadline:        # discovery: until the node's own services are seen
        used = {key: {name for name, _ in query(node, "/")} for key, query in queries.items()}
        if f"/{node}/get_parameters" in used[("service", "reply")]:
            break
        time.sleep(0.1)
    assert f"/{node}/get_parameters" in used[("service", "reply")], used
    for key, names in used.items():
        assert names <= table.get(key, set()), (key, names - table.get(key, set()))


@pytest.mark.parametrize("enclave_files", [False, True])
def test_with_security_enforced_a_node_without_a_valid_enclave_does_not_start(tmp_path, enclave_files):
    """Fails closed: no keystore enclave, or one whose files are not certificates (and, with the
    pip wheels, a Fast DDS built without its security plugins), and the node exits; it never
    serves unsecured (docs/security.md)."""
    if enclave_files:
        enclave = tmp_path / "enclaves" / "pitch_sim" / "pitch_model"
        enclave.mkdir(parents=True)
        for name in ("identity_ca.cert.pem", "cert.pem", "key.pem", "permissions_ca.cert.pem", "governance.p7s", "permissions.p7s"):
            (enclave / name).write_text("not a certificate\n")
    env = {**os.environ, "ROS_SECURITY_ENABLE": "true", "ROS_SECURITY_STRATEGY": "Enforce", "ROS_SECURITY_KEYSTORE": str(tmp_path)}
    run = subprocess.run([sys.executable, "-m", "pitch_model.node.model_node", "--ros-args", "--enclave", "/pitch_sim/pitch_model"],
                         env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode != 0 and "DOF" not in run.stdout + run.stderr      # its start-up line: "pitcher ..., 34 DOF; ..."
    assert "security" in run.stderr.lower(), run.stderr[-2000:]
