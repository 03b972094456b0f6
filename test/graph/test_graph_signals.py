"""Stopping the graph runner with a signal stops every node it started.

``python -m dp_vessel_sim.graph`` (what ``make demo`` runs) starts each node in its
own session, so a signal to the runner alone never reaches them: the runner must
stop them itself. The test starts the runner as a user would, waits until the
plant is stepping, sends SIGTERM (as ``timeout``, systemd or CI would) or SIGHUP (a
closed terminal) to the runner's PID only, and asserts that the runner exits with
128 + signal and that none of the node processes it had started is still alive.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dp_runtime.process import ros_env

pytestmark = pytest.mark.graph

REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[-1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != "Z":  # fields[1] = ppid (proc(5))
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[-1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP], ids=["SIGTERM", "SIGHUP"])
def test_signal_to_the_runner_stops_every_node(tmp_path: Path, sig: signal.Signals) -> None:
    env = ros_env()
    cmd = [sys.executable, "-m", "dp_vessel_sim.graph", str(SCENARIO), "--duration", "900", "--rtf", "5"]
    runner = subprocess.Popen(
        [*cmd, "--out", str(tmp_path)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    nodes: set[int] = set()
    try:
        # The plant is started last, once the others are up: wait for its log, then a little.
        deadline = time.monotonic() + 120.0
        while not (tmp_path / "logs" / "vessel_plant.log").exists():
            assert runner.poll() is None, runner.stdout.read()
            assert time.monotonic() < deadline, "graph did not start"
            nodes |= set(_children(runner.pid))
            time.sleep(0.2)
        # every node is a child of the runner: wait for all of them (a condition, not a time)
        while len(nodes) < 6:
            assert runner.poll() is None, runner.stdout.read()
            assert time.monotonic() < deadline, (
                f"expected every node as a child of the runner, got {sorted(nodes)}"
            )
            nodes |= set(_children(runner.pid))
            time.sleep(0.2)
        os.kill(runner.pid, sig)
        code = runner.wait(timeout=60.0)
        output = runner.stdout.read()
        assert code == 128 + sig, output
        assert "every node stopped" in output
        left = [pid for pid in nodes if _alive(pid)]
        assert left == [], f"node processes left running after {sig.name}: {left}"
    finally:
        # Whatever happened above, nothing of this test survives it.
        for pid in [runner.pid, *nodes]:
            if _alive(pid):
                os.killpg(os.getpgid(pid), signal.SIGKILL)
        runner.wait(timeout=10.0)
