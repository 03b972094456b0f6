"""Run the whole node graph, one OS process per node, as a user would.

No launch system: each node is started with :mod:`dp_runtime.process`
(exactly the executable ``ros2 run`` runs) with ``-p`` overrides taken from a
scenario file, the recorder first, the plant (owner of ``/clock``) last once
every node is visible in the ROS graph.  This process joins the graph with a
small monitor node that publishes the scenario's set point (transient-local)
and prints progress (sim time, position and heading error).  When the plant
reaches the duration it exits; then every node is stopped by its process
group, last started first, and the recorder closes the bag.

Used by ``make demo``, the graph test and ``bench/graph_rtf.py``::

    python -m dp_vessel_sim.graph config/scenarios/exp6_full_environment_noise.yaml \\
        --duration 600 --rtf 10 --out runs/demo

With ``--namespace NS`` every node (and the monitor) runs in ``/NS``, so all the
vessel's topics are ``/NS/dp/...``; a second graph with ``--namespace NS2
--follow-clock`` in the same ``ROS_DOMAIN_ID`` adds a second vessel whose plant
steps to the first one's ``/clock``.
"""

from __future__ import annotations

import argparse
import math
import os
import random
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.cli import checked_duration
from dp_core.config import ConfigError
from dp_core.frames import wrap_angle
from dp_core.gating import freeze_samples_for
from dp_core.paths import config_path, output_folder
from dp_core.sensors import sensor_seed
from dp_core.simulate import Scenario
from dp_runtime.process import NodeGroup, ros_env

__all__ = ["GraphRun", "run_graph"]

# Only the recorder is niced: a niced GPS delivered its fixes 0.2 s of sim time late at
# rtf 20, and its first fix up to 17 s late, on the saturated 2-core machine.
RECORDER_NICENESS = 5
# Wall seconds the plant holds sim time for a restarted controller's first command
# (``restart_controller_at``): above a controller's start-up on the loaded 2-core machine.
RESTART_WAIT_S = 15.0
NODES_REQUIRED = ("bag_recorder", "gps", "gyro", "anemometer", "disturbances")
# The rtf the graph holds on the project's 2-core machine (README, bench/graph_rtf.py): the
# wall-clock budget of a run (a hang guard) is 60 s plus three times its length at the
# asked rtf or at this one, whichever is slower, since a faster ask is not always achieved.
RTF_HELD = 10.0


@dataclass
class GraphRun:
    """What a graph run produced."""

    out_dir: Path
    bag: Path
    duration: float
    rtf: float
    wall_seconds: float
    exit_codes: dict[str, int] = field(default_factory=dict)
    final_sim_time: float = 0.0
    errors: list[tuple[float, float, float]] = field(default_factory=list)  # (t, horizontal m, heading rad)
    poses: list[tuple[float, float, float, float]] = field(default_factory=list)  # (t, north, east, psi)
    diagnostics: dict[str, dict[str, str]] = field(default_factory=dict)  # latest values per status name
    pids: dict[str, int] = field(default_factory=dict)  # exe -> pid (= process group id)
    # Wall-clock receive times (s, monotonic) at the monitor, keyed by header stamp (ns):
    # a gyro sample and the command computed from it carry the same stamp.
    gyro_wall: dict[int, float] = field(default_factory=dict)
    command_wall: dict[int, float] = field(default_factory=dict)
    odom_wall: list[tuple[float, float]] = field(default_factory=list)  # (sim t, wall t)
    # Controller kill and restart (``restart_controller_at``): sim time of the kill, and
    # sim stamps of every command seen by the monitor (the outage is the gap around it).
    restarted_at: float | None = None
    command_stamps: list[float] = field(default_factory=list)

    def command_outage_s(self) -> float:
        """Sim time without commands around the controller restart (nan without one)."""
        if self.restarted_at is None:
            return math.nan
        # the largest gap between consecutive commands from just before the kill on (the
        # old controller's last commands may carry stamps past the monitor's kill time)
        t = np.sort(np.asarray(self.command_stamps))
        t = t[t >= self.restarted_at - 1.0]
        if t.size < 2 or t[-1] <= self.restarted_at:
            return math.inf
        return float(np.diff(t).max())

    def latencies_ms(self) -> np.ndarray:
        """Gyro publication -> command latency (ms) for every command with a matching gyro stamp."""
        common = sorted(set(self.gyro_wall) & set(self.command_wall))
        return np.array([1e3 * (self.command_wall[k] - self.gyro_wall[k]) for k in common])

    def achieved_rtf(self) -> float:
        """Sim seconds per wall second over the run, from the ground-truth odometry."""
        if len(self.odom_wall) < 2:
            return math.nan
        (t0, w0), (t1, w1) = self.odom_wall[0], self.odom_wall[-1]
        return (t1 - t0) / max(1e-9, w1 - w0)


def _domain_from_env() -> int | None:
    """The user's ``ROS_DOMAIN_ID`` if set (and valid), else None."""
    text = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return None
    try:
        domain = int(text)
    except ValueError:
        raise ConfigError(f"ROS_DOMAIN_ID={text!r}: must be an integer 0..232") from None
    if not 0 <= domain <= 232:
        raise ConfigError(f"ROS_DOMAIN_ID={text!r}: must be an integer 0..232")
    return domain


def _namespace(ns: str) -> str:
    """``"vessel2"`` or ``"/vessel2"`` -> ``"/vessel2"``; ``""`` -> ``"/"``."""
    ns = ns.strip().strip("/")
    return "/" + ns if ns else "/"


def _p(name: str, value: object) -> list[str]:
    if isinstance(value, bool):
        value = "true" if value else "false"
    return ["-p", f"{name}:={value}"]


def node_arguments(sc: Scenario, controller: str = "lqg") -> dict[str, tuple[str, str, list[str]]]:
    """``{exe: (package, executable, ros_args)}`` for every node of a scenario's graph."""
    f = {k: str(v) for k, v in sc.files.items()}
    ctrl_exe = f"{controller}_controller"
    ctrl_args = [
        *_p("vessel_file", f["vessel"]),
        *_p("thrusters_file", f["thrusters"]),
        *_p("sensors_file", f["sensors"]),
        # the batch simulator's rule (dp_core.simulate.build): freeze detection with noise
        *_p("freeze_samples", freeze_samples_for(sc.sensor_noise)),
    ]
    if controller == "lqg":
        ctrl_args += _p("controller_file", f["controller"])
        if sc.integral is not None:
            ctrl_args += _p("integral", sc.integral)
    else:
        ctrl_args += _p("controller_file", str(Path(f["controller"]).with_name("pid.yaml")))
    return {
        "gps": (
            "dp_sensors",
            "gps",
            [
                *_p("sensors_file", f["sensors"]),
                *_p("seed", sensor_seed(sc.seed, "gps")),
                *_p("noise_enabled", sc.sensor_noise),
                *(_p("faults_file", str(sc.path.resolve())) if sc.faults else []),
            ],
        ),
        "gyro": (
            "dp_sensors",
            "gyro",
            [
                *_p("sensors_file", f["sensors"]),
                *_p("seed", sensor_seed(sc.seed, "gyro")),
                *_p("noise_enabled", sc.sensor_noise),
                *(_p("faults_file", str(sc.path.resolve())) if sc.faults else []),
            ],
        ),
        "anemometer": (
            "dp_sensors",
            "anemometer",
            [
                *_p("sensors_file", f["sensors"]),
                *_p("seed", sensor_seed(sc.seed, "anemometer")),
                *_p("noise_enabled", sc.sensor_noise),
                *(_p("faults_file", str(sc.path.resolve())) if sc.faults else []),
            ],
        ),
        "disturbances": ("dp_vessel_sim", "disturbances", _p("scenario_file", str(sc.path.resolve()))),
        ctrl_exe: ("dp_controller", ctrl_exe, ctrl_args),
    }


def run_graph(
    scenario_path: str | Path,
    out_dir: str | Path,
    duration: float | None = None,
    rtf: float = 10.0,
    domain_id: int | None = None,
    controller: str = "lqg",
    progress: Callable[[str], None] | None = print,
    progress_period: float = 2.0,
    startup_timeout: float = 30.0,
    measure_latency: bool = False,
    inject: Callable[[object, float], None] | None = None,
    namespace: str = "",
    follow_clock: bool = False,
    setpoint: Any = None,
    foxglove_port: int | None = None,
    on_start: Callable[[dict[str, int]], None] | None = None,
    restart_controller_at: float | None = None,
) -> GraphRun:
    """Run the scenario's graph until the plant has simulated ``duration`` s.

    Parameters
    ----------
    scenario_path : path
        A ``config/scenarios/*.yaml`` file.
    out_dir : path
        Receives ``bag/`` (rosbag2 MCAP) and ``logs/<exe>.log``.
    duration : float, optional
        Sim seconds (default: the scenario's).
    rtf : float
        Real-time factor of the plant.
    domain_id : int, optional
        ROS_DOMAIN_ID (default: the user's ``ROS_DOMAIN_ID``, else a random one in
        1..101 so that unrelated runs do not meet).
    controller : {"lqg", "pid"}
        Which controller node to run.
    progress : callable, optional
        Receives one progress line every ``progress_period`` wall seconds.
    measure_latency : bool
        Also record wall-clock receive times of gyro samples and commands
        (:meth:`GraphRun.latencies_ms`).
    inject : callable, optional
        Called as ``inject(monitor_node, sim_time)`` about every 0.1 s of wall time
        while the plant runs (tests use it to publish garbage into the graph).
    namespace : str
        ROS namespace of every node (``""``: the root namespace).
    follow_clock : bool
        The plant follows an existing ``/clock`` (another vessel's graph in the same
        domain) instead of publishing one.
    setpoint : array_like, shape (3,), optional
        Set point [north, east, psi] (default: the scenario's).
    foxglove_port : int, optional
        Also start the ``foxglove_bridge`` node on this port (127.0.0.1).
    on_start : callable, optional
        Called with ``{exe: pid}`` (pid = process group) once the plant is started
        (benchmarks use it to kill a node mid-run).
    restart_controller_at : float, optional
        Sim time at which the controller process is killed (SIGKILL to its process group,
        as a crash) and started again with the same arguments: the restart transient of
        issue 11.  The plant holds sim time for the new process's first command, up to
        ``RESTART_WAIT_S`` of wall time (its ``command_wait_timeout_s``), as a real
        controller restarts in seconds; the sim time without commands that remains is
        :meth:`GraphRun.command_outage_s` (the plant holds the last command for its
        ``command_timeout_s``, then ramps the thrusters to zero).
    """
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu, JointState

    from dp_interfaces import convert, validate
    from dp_interfaces.topics import TOPICS
    from dp_runtime.node import make_executor

    sc = Scenario.load(scenario_path)
    sp = sc.setpoint if setpoint is None else np.asarray(setpoint, dtype=float)
    ns = _namespace(namespace)
    ns_args = [] if ns == "/" else ["-r", f"__ns:={ns}"]
    T = sc.duration if duration is None else float(duration)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    bag = out / "bag"
    if domain_id is None:
        domain_id = _domain_from_env()
    domain = random.randint(1, 101) if domain_id is None else domain_id
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env = ros_env(domain_id=domain)
    run = GraphRun(out_dir=out, bag=bag, duration=T, rtf=rtf, wall_seconds=0.0)

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    # rclpy's own handlers only shut the monitor's context down; a SIGTERM or SIGHUP
    # (timeout(1), a closed terminal, CI) must unwind through the ``finally`` below so
    # that every node process is stopped, never orphaned.
    previous = _raise_on_signals()
    node = rclpy.create_node("dp_graph_monitor", namespace=ns, context=context)
    executor = make_executor(context)
    executor.add_node(node)
    setpoint_pub = TOPICS.setpoint.publisher(node)
    state: dict[str, object] = {"t": 0.0}

    def on_odom(msg: Odometry) -> None:
        if validate.validate_odometry(msg) is not None:
            return  # somebody else's garbage on the topic: not the plant's ground truth
        eta, _ = convert.parse_odometry(msg)
        t = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        e = eta - sp
        state["t"] = t
        run.errors.append((t, math.hypot(e[0], e[1]), float(wrap_angle(e[2]))))
        run.poses.append((t, float(eta[0]), float(eta[1]), float(eta[2])))
        run.odom_wall.append((t, time.monotonic()))

    def stamp_ns(msg: object) -> int:
        st = msg.header.stamp  # type: ignore[attr-defined]
        return st.sec * 1_000_000_000 + st.nanosec

    def on_gyro(msg: Imu) -> None:
        run.gyro_wall[stamp_ns(msg)] = time.monotonic()

    def on_command(msg: JointState) -> None:
        run.command_wall[stamp_ns(msg)] = time.monotonic()

    def on_diag(msg: DiagnosticArray) -> None:
        for st in msg.status:
            run.diagnostics[st.name] = {kv.key: kv.value for kv in st.values} | {"_message": st.message}

    TOPICS.odom.subscription(node, on_odom)
    TOPICS.diagnostics.subscription(node, on_diag)
    if measure_latency:
        TOPICS.imu.subscription(node, on_gyro)
        TOPICS.command.subscription(node, on_command)
    if restart_controller_at is not None:

        def on_command_stamp(msg: JointState) -> None:
            run.command_stamps.append(stamp_ns(msg) * 1e-9)

        TOPICS.command.subscription(node, on_command_stamp)

    def spin_for(seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=min(0.05, max(0.0, end - time.monotonic())))

    wall0 = time.monotonic()
    group = NodeGroup(env=env, log_dir=out / "logs", stop_timeout=10.0)
    try:
        group.start(
            "dp_vessel_sim",
            "bag_recorder",
            ros_args=[*ns_args, *_p("output", str(bag)), *_p("use_sim_time", True)],
            # The recorder's reliable queues let it lag; the control loop must not.
            niceness=RECORDER_NICENESS,
        )
        args = node_arguments(sc, controller)
        if foxglove_port is not None:
            args["foxglove_bridge"] = (
                "dp_vessel_sim",
                "foxglove_bridge",
                _p("port", int(foxglove_port)),
            )
        for pkg, exe, ros_args in args.values():
            group.start(pkg, exe, ros_args=[*ns_args, *ros_args])
        wanted = {*NODES_REQUIRED, f"{controller}_controller"}
        deadline = time.monotonic() + startup_timeout
        while True:
            names = {n for n, n_ns in node.get_node_names_and_namespaces() if n_ns == ns}
            dead = [p.exe for p in group.processes if not p.alive]
            if dead:
                raise RuntimeError(
                    f"node(s) exited during start-up: {', '.join(dead)} (logs in {out / 'logs'})"
                )
            # Node names appear as soon as a node exists; its publishers and subscriptions
            # only once its constructor has run (the controller designs its gains first).
            # Start the plant when every endpoint of the graph (except the plant's own) is
            # there, or the first samples go unheard.
            if wanted <= names and not _missing_endpoints(node, controller, ns):
                break
            if time.monotonic() > deadline:
                missing = sorted(wanted - names) or _missing_endpoints(node, controller, ns)
                raise RuntimeError(f"nodes not up after {startup_timeout:g} s: {missing}")
            spin_for(0.2)
        setpoint_pub.publish(convert.pose_msg(sp, 0.0))
        spin_for(1.0)  # let the recorder and controller match every publisher
        plant = group.start(
            "dp_vessel_sim",
            "vessel_plant",
            ros_args=[
                *ns_args,
                *_p("follow_clock", follow_clock),
                *_p("scenario_file", str(sc.path.resolve())),
                *_p("rtf", float(rtf)),
                *_p("duration_s", float(T)),
                # Its subscribers in the topic table, and this monitor.
                *_p(
                    "wait_for_odom_subscribers",
                    len(TOPICS.odom.receivers) + 1 + (foxglove_port is not None),
                ),
                # A restarted controller takes seconds of wall time to start: the plant holds
                # sim time for it (as for any late command) instead of letting tens of sim
                # seconds pass at the run's rtf without a controller.
                *(() if restart_controller_at is None else _p("command_wait_timeout_s", RESTART_WAIT_S)),
            ],
        )
        if on_start is not None:
            on_start({p.exe: p.pid for p in group.processes})
        budget = 60.0 + 3.0 * T / min(rtf, RTF_HELD)
        next_report = time.monotonic() + progress_period
        while plant.alive:
            spin_for(0.1)
            if inject is not None:
                inject(node, float(state["t"]))  # type: ignore[arg-type]
            now_t = float(state["t"])  # type: ignore[arg-type]
            due = restart_controller_at is not None and now_t >= restart_controller_at
            if due and run.restarted_at is None:
                run.restarted_at = now_t
                _restart(group, args, f"{controller}_controller", ns_args)
            if progress is not None and time.monotonic() >= next_report:
                next_report += progress_period
                if run.errors:
                    t, eh, ep = run.errors[-1]
                    elapsed = time.monotonic() - wall0
                    progress(
                        f"  sim {t:7.1f} / {T:.0f} s   position error {eh:5.2f} m   "
                        f"heading error {math.degrees(ep):+5.2f} deg   (wall {elapsed:5.1f} s)"
                    )
            if time.monotonic() - wall0 > budget:
                raise RuntimeError(f"graph run exceeded its wall-clock budget of {budget:.0f} s")
        if plant.returncode not in (0, None):
            raise RuntimeError(f"vessel_plant exited with status {plant.returncode} (see {out / 'logs'})")
        spin_for(0.5)  # last messages reach the recorder
        run.final_sim_time = float(state["t"])  # type: ignore[arg-type]
    finally:
        run.pids = {p.exe: p.pid for p in group.processes}
        try:
            run.exit_codes = group.stop_all()
        finally:
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=context)
            _restore_signals(previous)
    run.wall_seconds = time.monotonic() - wall0
    return run


def _restart(
    group: NodeGroup, args: dict[str, tuple[str, str, list[str]]], exe: str, ns_args: list[str]
) -> None:
    """Kill node ``exe`` as a crash would (SIGKILL to its process group) and start it again."""
    proc = next(p for p in group.processes if p.exe == exe and p.alive)
    if proc.pid != os.getpgrp():
        os.killpg(proc.pid, signal.SIGKILL)
    proc.stop(timeout=5.0)  # reaps it (and anything left in its group)
    group.processes.remove(proc)
    pkg, exe_, ros_args = args[exe]
    group.start(pkg, exe_, ros_args=[*ns_args, *ros_args])


def _missing_endpoints(node: Any, controller: str, namespace: str = "/") -> list[str]:
    """Endpoints of the topic table in ``namespace`` not yet seen by ``node`` (the plant's excluded)."""
    from dp_interfaces.topics import TOPICS

    def actual(name: str) -> str:
        return f"{controller}_controller" if name == "lqg_controller" else name

    def names(infos: Any) -> set[str]:
        return {i.node_name for i in infos if i.node_namespace == namespace}

    missing = []
    for topic in TOPICS.values():
        if topic.is_global:
            continue
        name = topic.resolved(namespace)
        pubs = names(node.get_publishers_info_by_topic(name))
        subs = names(node.get_subscriptions_info_by_topic(name))
        if topic.sender not in ("vessel_plant", "user") and actual(topic.sender) not in pubs:
            missing.append(f"{actual(topic.sender)} -> {name}")
        for sub in topic.receivers:
            if sub != "vessel_plant" and actual(sub) not in subs:
                missing.append(f"{name} -> {actual(sub)}")
    return missing


class GraphInterrupted(SystemExit):
    """Raised in the main thread by SIGINT, SIGTERM or SIGHUP while the graph runs."""


_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _raise_on_signals() -> dict[int, Any]:
    if threading.current_thread() is not threading.main_thread():
        return {}  # signal handlers can only be set in the main thread; the caller owns them

    raised = []

    def handler(signum: int, frame: object) -> None:
        if raised:
            return  # already unwinding: let the clean-up (bounded by its timeouts) finish
        raised.append(signum)
        raise GraphInterrupted(128 + signum)

    return {sig: signal.signal(sig, handler) for sig in _STOP_SIGNALS}


def _restore_signals(previous: dict[int, Any]) -> None:
    for sig, old in previous.items():
        signal.signal(sig, old)


def summarize(run: GraphRun, warmup: float) -> dict[str, float]:
    """RMS/p95/max horizontal and heading error of the monitor's ground-truth samples."""
    arr = np.array([e for e in run.errors if e[0] >= warmup])
    if arr.size == 0:
        return {}
    h, p = arr[:, 1], np.abs(arr[:, 2])
    return {
        "horizontal_rms_m": float(np.sqrt(np.mean(h**2))),
        "horizontal_p95_m": float(np.percentile(h, 95)),
        "horizontal_max_m": float(h.max()),
        "heading_rms_deg": float(np.degrees(np.sqrt(np.mean(p**2)))),
        "heading_max_deg": float(np.degrees(p.max())),
    }


def analyze(run: GraphRun, sc: Scenario) -> int:
    """Run ``dp-analyze`` on the run's bag into ``<out>/analysis``; print the headline numbers."""
    import json

    from dp_analysis import main as analyze_main

    out = run.out_dir / "analysis"
    code = analyze_main(
        [
            str(run.bag),
            "--out",
            str(out),
            "--warmup",
            str(min(sc.warmup, 0.5 * run.duration)),
            "--thrusters",
            str(sc.files["thrusters"]),
            "--sensors",
            str(sc.files["sensors"]),
        ]
    )
    if code != 0:
        return code
    m = json.loads((out / "metrics.json").read_text())
    print(f"report:  {out / 'report.md'}")
    print(f"metrics: {out / 'metrics.json'}")
    flat = {}
    for k, v in m.items():
        if isinstance(v, dict):
            flat.update({f"{k}.{kk}": vv for kk, vv in v.items() if isinstance(vv, int | float)})
        elif isinstance(v, int | float):
            flat[k] = v
    for k, v in flat.items():
        if any(w in k for w in ("rms", "p95", "max", "peak")) and "rate" not in k:
            print(f"  {k:>44}: {v:.3f}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m dp_vessel_sim.graph SCENARIO [--duration S] [--rtf X] [--out DIR] [--analyze]``."""
    ap = argparse.ArgumentParser(description="Run the DP node graph (one process per node).")
    ap.add_argument(
        "scenario",
        type=Path,
        nargs="?",
        default=None,
        help="scenario YAML (default: scenarios/exp6_full_environment_noise.yaml of the configuration)",
    )
    ap.add_argument("--duration", type=float, default=None, help="sim seconds (default: the scenario's)")
    ap.add_argument("--rtf", type=float, default=10.0, help="real-time factor (default 10)")
    ap.add_argument("--out", type=Path, default=None, help="output folder (default runs/<timestamp>)")
    ap.add_argument("--controller", choices=("lqg", "pid"), default="lqg")
    ap.add_argument("--analyze", action="store_true", help="run dp-analyze on the bag afterwards")
    ap.add_argument(
        "--namespace", default="", metavar="NS", help="ROS namespace of every node (topics /NS/dp/...)"
    )
    ap.add_argument(
        "--follow-clock",
        action="store_true",
        help="follow the /clock of a graph already running in this ROS_DOMAIN_ID (a second vessel)",
    )
    ap.add_argument(
        "--foxglove",
        type=int,
        default=None,
        metavar="PORT",
        help="also serve a live view on ws://127.0.0.1:PORT",
    )
    a = ap.parse_args(argv)
    try:
        if a.scenario is None:
            a.scenario = config_path("scenarios/exp6_full_environment_noise.yaml")
        sc = Scenario.load(a.scenario)
        domain = _domain_from_env()
        checked_duration(sc, a.duration)
        from dp_vessel_sim.vessel_plant import RTF_RANGE  # the plant's parameter range (rclpy)

        if not (math.isfinite(a.rtf) and RTF_RANGE[0] <= a.rtf <= RTF_RANGE[1]):
            raise ConfigError(f"--rtf: must be in [{RTF_RANGE[0]:g}, {RTF_RANGE[1]:g}], got {a.rtf:g}")
        from rclpy.exceptions import InvalidNamespaceException
        from rclpy.validate_namespace import validate_namespace

        try:
            validate_namespace(_namespace(a.namespace))
        except InvalidNamespaceException as exc:
            reason = str(exc).splitlines()[0].rstrip(":").removeprefix("Invalid namespace: ")
            raise ConfigError(f"--namespace: {a.namespace!r} is not a ROS namespace: {reason}") from None
        if a.foxglove is not None and not 0 <= a.foxglove <= 65535:
            raise ConfigError(f"--foxglove: a port in 0..65535, got {a.foxglove}")
        out = output_folder(a.out or Path("runs") / time.strftime("%Y%m%d-%H%M%S"))
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    T = sc.duration if a.duration is None else a.duration
    if domain is None:
        domain = random.randint(1, 101)
        where = f"ROS_DOMAIN_ID {domain} (random; set ROS_DOMAIN_ID to choose)"
    else:
        where = f"ROS_DOMAIN_ID {domain}"
    print(f"{sc.name}: {sc.description}; {T:g} s of sim time at rtf {a.rtf:g}, one process per node, {where}")
    try:
        run = run_graph(
            a.scenario,
            out,
            a.duration,
            a.rtf,
            domain_id=domain,
            controller=a.controller,
            namespace=a.namespace,
            follow_clock=a.follow_clock,
            foxglove_port=a.foxglove,
        )
    except GraphInterrupted as exc:
        print(f"interrupted: every node stopped; partial bag in {out / 'bag'}", flush=True)
        return int(exc.code)
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"all nodes stopped (exit codes {run.exit_codes}); wall time {run.wall_seconds:.1f} s")
    print(f"bag:     {run.bag}")
    print(f"logs:    {out / 'logs'}")
    return analyze(run, sc) if a.analyze else 0


if __name__ == "__main__":
    sys.exit(main())
