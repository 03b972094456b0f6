"""README's "Nodes and parameters" table names exactly the parameters each node declares.

Every node is built in process (a private rclpy context, nothing spun) and its declared
parameter names are compared with the table's, in both directions; ``{a,b}`` and
``{dof}`` (surge, sway, yaw) in the table expand to one name each, and the
``pid_controller`` row reads "as lqg_controller without ..., with ...".
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import pytest
from rclpy.parameter import Parameter

from dp_controller.lqg_controller import LqgControllerNode
from dp_controller.pid_controller import PidControllerNode
from dp_sensors.anemometer import AnemometerNode
from dp_sensors.gps import GpsNode
from dp_sensors.gyro import GyroNode
from dp_vessel_sim.bag_recorder import BagRecorder
from dp_vessel_sim.disturbances import DisturbanceNode
from dp_vessel_sim.foxglove_bridge import FoxgloveBridge
from dp_vessel_sim.vessel_plant import VesselPlant

pytestmark = pytest.mark.ros

README = Path(__file__).resolve().parents[2] / "README.md"
# rclpy's own parameters, on every node
BUILT_IN = {"use_sim_time", "start_type_description_service"}
NODES = {
    "vessel_plant": (VesselPlant, {}),
    "disturbances": (DisturbanceNode, {}),
    "gps": (GpsNode, {}),
    "gyro": (GyroNode, {}),
    "anemometer": (AnemometerNode, {}),
    "lqg_controller": (LqgControllerNode, {}),
    "pid_controller": (PidControllerNode, {}),
    "bag_recorder": (BagRecorder, {"output": "{tmp}/bag"}),
    "foxglove_bridge": (FoxgloveBridge, {"port": 0}),
}


def _expand(name: str) -> list[str]:
    """``max_error_{surge,sway}_m`` -> both names; ``{dof}`` -> surge, sway, yaw."""
    name = name.replace("{dof}", "{surge,sway,yaw}")
    parts = re.split(r"(\{[^}]*\})", name)
    options = [p[1:-1].split(",") if p.startswith("{") else [p] for p in parts]
    return ["".join(c) for c in itertools.product(*options)]


def _names(cell: str) -> set[str]:
    cell = re.sub(r"\([^)]*\)", "", cell)  # remarks in parentheses
    return {n for item in re.split(r",(?![^{]*\})", cell) for n in _expand(item.strip()) if n}


def readme_table() -> dict[str, set[str]]:
    text = README.read_text()
    section = text.split("## Nodes and parameters", 1)[1].split("\n## ", 1)[0]
    rows = [ln for ln in section.splitlines() if ln.startswith("| ") and not ln.startswith("| node |")]
    table: dict[str, set[str]] = {}
    node = ""
    for row in rows:
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        node = cells[0] or node
        table.setdefault(node, set())
        param = cells[1]
        m = re.match(r"as (\w+) without the LQR limits \(([^)]*)\), with (.*)", param)
        if m:
            base, without, with_ = m.groups()
            drop = [re.compile(w.strip().replace("*", ".*") + "$") for w in without.split(",")]
            kept = {n for n in table[base] if not any(d.match(n) for d in drop)}
            table[node] |= kept | _names(with_)
        else:
            table[node] |= _names(param)
    return table


@pytest.mark.parametrize("node_name", sorted(NODES))
def test_readme_names_every_declared_parameter(node_name: str, context, tmp_path: Path) -> None:
    cls, overrides = NODES[node_name]
    params = [
        Parameter(k, value=v.format(tmp=tmp_path) if isinstance(v, str) else v) for k, v in overrides.items()
    ]
    node = cls(context=context, parameter_overrides=params)
    try:
        declared = set(node.list_parameters([], 0).names) - BUILT_IN
    finally:
        node.destroy_node()
    documented = readme_table()[node_name]
    assert not declared - documented, f"{node_name}: declared, not in README: {sorted(declared - documented)}"
    assert not documented - declared, f"{node_name}: in README, not declared: {sorted(documented - declared)}"
