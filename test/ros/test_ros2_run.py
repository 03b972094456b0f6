"""Every executable is where ``ros2 run`` looks, starts a node, and stops cleanly by process group.

All executables are started at once (module fixture) to keep the file fast;
each test then checks its own: the ament index gives the package prefix,
``lib/<pkg>/<exe>`` is an executable file, the node appears in the ROS graph
seen from an in-test rclpy node, and stopping its process group leaves no
process and no node behind.  A missing executable or node module fails.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from dp_runtime import process
from dp_runtime.process import (
    ExecutableNotFound,
    NodeGroup,
    NodeProcess,
    executable_path,
    group_members,
    ros2_run_command,
    ros_env,
)

pytestmark = [pytest.mark.ros, pytest.mark.graph]

REPO = Path(__file__).resolve().parents[2]

EXECUTABLES = [
    ("dp_vessel_sim", "vessel_plant"),
    ("dp_vessel_sim", "disturbances"),
    ("dp_vessel_sim", "bag_recorder"),
    ("dp_sensors", "gps"),
    ("dp_sensors", "gyro"),
    ("dp_sensors", "anemometer"),
    ("dp_controller", "lqg_controller"),
    ("dp_controller", "pid_controller"),
]
START_TIMEOUT_S = 30.0  # 8 Python processes importing rclpy/numpy/scipy on a 2-core machine
# A node that has left is looked for by an observer created after its process ended: a
# long-lived observer can keep a stopped node for good (rmw_fastrtps applies a graph
# update taken after the participant's removal, re-adding the node; see docs/ros-tooling.md).
# A fresh observer learns only of live participants; it waits to see the graph's live
# nodes first, so an empty answer is not just discovery not having run yet.


def _cases() -> list:
    return [pytest.param(pkg, exe, id=f"{pkg}/{exe}") for pkg, exe in EXECUTABLES]


def _params_file(install_base: Path, pkg: str, exe: str) -> Path | None:
    path = install_base / "dp_config" / "share" / "dp_config" / "nodes" / f"{exe}.yaml"
    return path if path.is_file() else None


@pytest.fixture(scope="module")
def harness(make_harness) -> Iterator:
    h = make_harness(f"test_ros2_run_{os.getpid()}")
    try:
        yield h
    finally:
        h.close()


@pytest.fixture(scope="module")
def started(child_env: dict[str, str], install_base: Path, tmp_path_factory) -> Iterator[dict]:
    """Start every executable that can be found; stop all at the end whatever happened."""
    # As `ros2 run` on a sourced workspace: the default files come from the dp_config package
    # in the ament index, not from DP_CONFIG_DIR.
    env = {k: v for k, v in child_env.items() if k != "DP_CONFIG_DIR"}
    group = NodeGroup(env=env, log_dir=tmp_path_factory.mktemp("ros2_run_logs"))
    # the recorder's default output is runs/<UTC>/bag under the working directory
    bag = tmp_path_factory.mktemp("ros2_run_bag") / "bag"
    extra = {"bag_recorder": ["-p", f"output:={bag}"]}
    procs: dict[tuple[str, str], NodeProcess | Exception] = {}
    with group:
        for pkg, exe in EXECUTABLES:
            try:
                procs[pkg, exe] = group.start(
                    pkg, exe, params_file=_params_file(install_base, pkg, exe), ros_args=extra.get(exe, [])
                )
            except (ExecutableNotFound, FileNotFoundError) as exc:
                procs[pkg, exe] = exc
        yield procs


@pytest.mark.parametrize(("pkg", "exe"), _cases())
def test_executable_starts_node_and_stops(
    pkg: str, exe: str, started: dict, harness, make_harness, child_env: dict[str, str], install_base: Path
) -> None:
    # where ros2 run looks: <prefix from the ament index>/lib/<pkg>/<exe>
    path = executable_path(pkg, exe, child_env["AMENT_PREFIX_PATH"])
    assert path == install_base / pkg / "lib" / pkg / exe
    assert path.is_file() and os.access(path, os.X_OK)

    proc = started[pkg, exe]
    if isinstance(proc, Exception):
        pytest.fail(f"could not start {pkg}/{exe}: {proc}")
    node_name = f"/{exe}"

    def appeared() -> bool:
        if not proc.alive:
            pytest.fail(f"{pkg}/{exe} exited with {proc.returncode}:\n{proc.log_text()[-2000:]}")
        return node_name in harness.node_names()

    harness.wait_for(appeared, START_TIMEOUT_S, f"node {node_name} in the graph")

    assert proc.stop(timeout=5.0) == 0, proc.log_text()[-2000:]
    assert not proc.alive
    assert group_members(proc.pid) == []
    live = {harness.node.get_fully_qualified_name()}
    live |= {f"/{e}" for (_, e), p in started.items() if isinstance(p, NodeProcess) and p.alive}
    observer = make_harness(f"test_ros2_run_after_{exe}_{os.getpid()}")
    try:
        observer.wait_for(
            lambda: live <= observer.node_names(), START_TIMEOUT_S, f"the live nodes {sorted(live)}"
        )
        observer.spin_for(1.0)
        assert node_name not in observer.node_names(), (
            f"{node_name} is still in the graph after its process ended"
        )
    finally:
        observer.close()
    assert "Traceback" not in proc.log_text()


def test_sigterm_is_a_clean_shutdown(node_group, ros) -> None:
    proc = node_group.start("dp_sensors", "gyro", ros_args=["-r", "__node:=gyro_sigterm"])
    ros.wait_for(
        lambda: "/gyro_sigterm" in ros.node_names() or not proc.alive, START_TIMEOUT_S, "gyro_sigterm"
    )
    assert proc.alive, proc.log_text()
    os.killpg(proc.pid, signal.SIGTERM)
    assert proc.wait(10.0) == 0, proc.log_text()
    assert "Traceback" not in proc.log_text()


# -- the starter itself ----------------------------------------------------------------


def test_ros_env_rules(install_base: Path) -> None:
    env = ros_env(domain_id=7, base={"PATH": os.environ["PATH"]}, install_base=install_base)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert env["ROS_DOMAIN_ID"] == "7"
    assert env["PYTHONUNBUFFERED"] == "1"
    prefixes = env["AMENT_PREFIX_PATH"].split(os.pathsep)
    assert sys.prefix in prefixes
    for pkg in ("dp_interfaces", "dp_core", "dp_sensors", "dp_vessel_sim", "dp_controller"):
        assert str(install_base / pkg) in prefixes
    # symlink install: the packages import from the build folders, as after `source install/setup.bash`
    assert any(p.endswith("dp_sensors") for p in env["PYTHONPATH"].split(os.pathsep))
    # the caller's choice wins
    env = ros_env(base={"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}, install_base=install_base)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    with pytest.raises(ValueError, match="domain_id"):
        ros_env(domain_id=300)


def test_executable_path_errors(child_env: dict[str, str]) -> None:
    search = child_env["AMENT_PREFIX_PATH"]
    with pytest.raises(ExecutableNotFound, match="package 'no_such_pkg' not found"):
        executable_path("no_such_pkg", "x", search)
    with pytest.raises(ExecutableNotFound, match=r"no executable 'nope'.*available: .*gps"):
        executable_path("dp_sensors", "nope", search)


def test_ros2_run_equivalent() -> None:
    cmd = ros2_run_command("dp_sensors", "gps", "config/nodes/gps.yaml", ["-p", "rate_hz:=2.0"])
    assert cmd == "ros2 run dp_sensors gps --ros-args --params-file config/nodes/gps.yaml -p rate_hz:=2.0"
    assert ros2_run_command("dp_sensors", "gyro") == "ros2 run dp_sensors gyro"


def test_cli_which(child_env: dict[str, str], install_base: Path) -> None:
    env = {**child_env, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    out = subprocess.run(
        [sys.executable, "-m", "dp_runtime.process", "which", "dp_sensors", "gps"],
        env=env,
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    )
    assert out.stdout.strip() == str(install_base / "dp_sensors" / "lib" / "dp_sensors" / "gps")


def test_cli_run_passes_ros_args_and_exit_status(child_env: dict[str, str], monkeypatch, capfd) -> None:
    for key in ("AMENT_PREFIX_PATH", "ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE"):
        monkeypatch.setenv(key, child_env[key])
    code = process.main(["run", "dp_sensors", "gyro", "--", "-p", "rate_hz:=0.0"])
    assert code == 2  # the node refused the parameter; the CLI returns its status
    err = capfd.readouterr().err  # the CLI's and the node's (inherited) stderr
    assert "ros2 run dp_sensors gyro --ros-args -p rate_hz:=0.0" in err
    assert "error: gyro: parameter 'rate_hz': must be a float in [0.01, 100.0], got 0.0" in err


def _stubborn(code: str) -> NodeProcess:
    popen = subprocess.Popen([sys.executable, "-c", code], start_new_session=True)
    return NodeProcess("test", "stubborn", popen, popen.args, None)


def test_stop_escalates_to_sigkill() -> None:
    proc = _stubborn(
        "import signal, time\n"
        "signal.signal(signal.SIGINT, signal.SIG_IGN)\n"
        "signal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
        "print('ready', flush=True)\n"
        "time.sleep(60)\n"
    )
    try:
        time.sleep(0.3)
        assert proc.alive
        t0 = time.monotonic()
        assert proc.stop(timeout=0.5) == -signal.SIGKILL
        assert time.monotonic() - t0 < 5.0
        assert group_members(proc.pid) == []
    finally:
        proc.stop(timeout=0.5)


def test_stop_kills_leftovers_in_the_group() -> None:
    # The leader exits on SIGINT; its child ignores SIGINT and would outlive it.
    proc = _stubborn(
        "import subprocess, sys, time\n"
        "subprocess.Popen([sys.executable, '-c', "
        "'import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); time.sleep(60)'])\n"
        "time.sleep(60)\n"
    )
    try:
        deadline = time.monotonic() + 10
        while len(group_members(proc.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert len(group_members(proc.pid)) == 2
        proc.stop(timeout=2.0)
        assert group_members(proc.pid) == []
    finally:
        proc.stop(timeout=0.5)


def test_node_group_stops_in_reverse_order_even_on_error(monkeypatch) -> None:
    order: list[str] = []

    class Fake:
        def __init__(self, exe: str) -> None:
            self.exe = exe

        def stop(self, timeout: float) -> int:
            order.append(self.exe)
            return 0

    group = NodeGroup(env={})
    monkeypatch.setattr(process, "start_node", lambda pkg, exe, **kw: Fake(exe))
    with pytest.raises(RuntimeError, match="boom"), group:
        group.start("p", "first")
        group.start("p", "second")
        raise RuntimeError("boom")
    assert order == ["second", "first"]


def test_plant_ctrl_c_while_stepping_is_quiet(node_group) -> None:
    """SIGINT while the plant's timer is publishing (rtf 200): no FATAL, no trace, one level per line."""
    import re

    scenario = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"
    for k in range(3):
        proc = node_group.start(
            "dp_vessel_sim",
            "vessel_plant",
            ros_args=[
                "-r",
                f"__node:=plant_ctrl_c_{k}",
                "-p",
                f"scenario_file:={scenario}",
                "-p",
                "rtf:=200.0",
            ],
        )
        name = f"[plant_ctrl_c_{k}]"  # the log file is shared by the runs: look at this one's lines

        def own(proc=proc, name=name) -> str:
            return "\n".join(line for line in proc.log_text().splitlines() if name in line or "Trace" in line)

        end = time.monotonic() + START_TIMEOUT_S
        while "no thruster command" not in own() and time.monotonic() < end:
            assert proc.alive, proc.log_text()
            time.sleep(0.05)
        time.sleep(0.3 * k)
        assert proc.stop(timeout=10.0) == 0, proc.log_text()
        log = proc.log_text().split(f"{name}: plant", 1)[1]
        assert "FATAL" not in log and "Traceback" not in log, log
        # the diagnostics state change is logged at its own level, without repeating it
        assert not re.search(r"\[(WARN|ERROR|INFO)\][^\n]*\]: (WARN|ERROR|OK): ", log), log
