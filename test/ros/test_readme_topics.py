"""README's topic table is the graph's contract as built (dp_interfaces.topics), both name forms."""

from __future__ import annotations

import re
from pathlib import Path

from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from dp_interfaces.topics import TOPICS

README = Path(__file__).resolve().parents[2] / "README.md"


def _rows() -> dict[str, list[str]]:
    text = README.read_text()
    table = text.split("## Topics", 1)[1].split("\n\n", 2)[1]
    rows = {}
    for line in table.splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        rows[cells[0]] = cells
    return rows


def test_every_topic_in_readme_with_its_type_and_qos() -> None:
    rows = _rows()
    assert set(rows) == set(TOPICS), "README topic table and dp_interfaces.topics differ"
    for name, topic in TOPICS.items():
        _, absolute, msg_type, _, qos, _ = rows[name]
        assert absolute == topic.resolved("/"), (name, absolute)
        assert name.startswith("/") == (name in ("/clock", "/diagnostics")), f"{name}: only these are global"
        assert msg_type == topic.type.replace("/msg/", "/"), name
        reliable = topic.qos.reliability == ReliabilityPolicy.RELIABLE
        assert qos.startswith("reliable" if reliable else "best effort"), (name, qos)
        assert ("transient-local" in qos) == (topic.qos.durability == DurabilityPolicy.TRANSIENT_LOCAL), name
        depth = re.search(r"depth (\d+)", qos)
        assert depth is not None and int(depth.group(1)) == topic.qos.depth, (name, qos, topic.qos.depth)


# The table names the controller node lqg_controller; README says controller and recorder.
README_NAMES = {"lqg_controller": "controller", "bag_recorder": "recorder"}


def test_readme_from_to_column_is_the_table() -> None:
    """README's from -> to column renders the table's sender and receivers (which
    test_topic_endpoints.py checks against the nodes)."""
    rows = _rows()

    def show(n: str) -> str:
        return README_NAMES.get(n, n)

    for name, topic in TOPICS.items():
        want = f"{show(topic.sender)} -> {', '.join(show(r) for r in topic.receivers)}"
        assert rows[name][3] == want, f"README {name}: {rows[name][3]!r}, table: {want!r}"
