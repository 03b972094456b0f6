"""Start the project's nodes as OS processes, the way ``ros2 run`` would.

There is no ros2cli in a PyPI-wheel ROS, so this
module finds the same file ``ros2 run <pkg> <exe>`` runs,
``<prefix of pkg in the ament index>/lib/<pkg>/<exe>``, and starts it with
an environment equivalent to ``source install/setup.bash``:

- ``AMENT_PREFIX_PATH`` holds the venv prefix (its ROS packages) and the
  colcon install prefixes; ``PYTHONPATH`` and the other variables come from
  the packages' colcon ``.dsv`` hooks;
- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless already set;
- ``ROS_DOMAIN_ID`` if asked; ``PYTHONUNBUFFERED=1`` so logs arrive in time.

Each node runs in its own session and process group; :meth:`NodeProcess.stop`
escalates SIGINT -> SIGTERM -> SIGKILL on that group and leaves nothing
behind.  :class:`NodeGroup` stops all it started, in reverse order, always.

Command line::

    python -m dp_runtime.process run dp_sensors gps --params-file config/nodes/gps.yaml -- -p seed:=3
    python -m dp_runtime.process which dp_sensors gps
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from types import TracebackType

from ament_index_python.packages import PackageNotFoundError, get_package_prefix

__all__ = [
    "ExecutableNotFound",
    "NodeGroup",
    "NodeProcess",
    "executable_path",
    "find_install_base",
    "group_members",
    "ros2_run_command",
    "ros_env",
    "start_node",
    "workspace_env",
]

# ROS 2 domain ids: 0..101 are safe on every platform, 0..232 are valid on Linux.
_MAX_DOMAIN_ID = 232


class ExecutableNotFound(FileNotFoundError):
    """The package or its executable is not where ``ros2 run`` would look."""


# -- environment -----------------------------------------------------------------


def find_install_base(start: str | os.PathLike[str] | None = None) -> Path | None:
    """The colcon install directory of the workspace this module belongs to, or None.

    Walks up from ``start`` (default: this file, symlinks resolved) looking for
    either a colcon install directory (``setup.sh`` + ``COLCON_IGNORE``) or a
    directory holding ``install/setup.sh``.
    """
    here = Path(start if start is not None else __file__).resolve()
    for d in (here, *here.parents):
        if (d / "setup.sh").is_file() and (d / "COLCON_IGNORE").exists():
            return d
        if (d / "install" / "setup.sh").is_file():
            return d / "install"
    return None


def _prepend(env: dict[str, str], name: str, value: str) -> None:
    parts = [p for p in env.get(name, "").split(os.pathsep) if p]
    if value not in parts:
        env[name] = os.pathsep.join([value, *parts])


def _append(env: dict[str, str], name: str, value: str) -> None:
    parts = [p for p in env.get(name, "").split(os.pathsep) if p]
    if value not in parts:
        env[name] = os.pathsep.join([*parts, value])


def _apply_dsv(env: dict[str, str], dsv: Path, prefix: Path) -> None:
    """Apply one colcon ``.dsv`` hook file (the format ``local_setup.sh`` interprets)."""
    for line in dsv.read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        kind, _, rest = line.partition(";")
        if kind == "source":
            target = Path(os.path.splitext(rest)[0] + ".dsv")
            target = target if target.is_absolute() else prefix / target
            if rest.endswith(".dsv") and target.is_file():
                _apply_dsv(env, target, prefix)
            continue
        name, *values = rest.split(";")
        if kind in ("set", "set-if-unset"):
            value = values[0] if values else ""
            candidate = prefix / value if value else prefix
            value = str(candidate) if candidate.exists() else value
            if kind == "set" or name not in env:
                env[name] = value
            continue
        for value in values:
            path = str(prefix / value) if value and not os.path.isabs(value) else (value or str(prefix))
            if kind == "prepend-non-duplicate-if-exists" and not os.path.exists(path):
                continue
            (_append if kind == "append-non-duplicate" else _prepend)(env, name, path)


def _workspace_packages(install_base: Path) -> list[tuple[str, Path]]:
    """(package, prefix) pairs of a colcon install dir, dependencies first."""
    index = Path("share") / "colcon-core" / "packages"
    deps: dict[str, set[str]] = {}
    prefixes: dict[str, Path] = {}
    merged = (install_base / index).is_dir()
    candidates = (
        [(p, install_base) for p in (install_base / index).iterdir()]
        if merged
        else [(d / index / d.name, d) for d in sorted(install_base.iterdir()) if d.is_dir()]
    )
    for marker, prefix in candidates:
        if marker.is_file() and not marker.name.startswith("."):
            text = marker.read_text().strip()
            deps[marker.name] = set(text.split(os.pathsep)) if text else set()
            prefixes[marker.name] = prefix
    ordered: list[str] = []
    while len(ordered) < len(deps):
        ready = sorted(n for n in deps if n not in ordered and deps[n] & set(deps) <= set(ordered))
        if not ready:  # a cycle: take the rest alphabetically
            ready = sorted(n for n in deps if n not in ordered)
        ordered.extend(ready)
    return [(name, prefixes[name]) for name in ordered]


def workspace_env(install_base: str | os.PathLike[str], base: Mapping[str, str]) -> dict[str, str]:
    """``base`` extended as ``source <install_base>/local_setup.bash`` would."""
    env = dict(base)
    install_base = Path(install_base)
    for name, prefix in _workspace_packages(install_base):
        dsv = prefix / "share" / name / "package.dsv"
        if dsv.is_file():
            _apply_dsv(env, dsv, prefix)
    _prepend(env, "COLCON_PREFIX_PATH", str(install_base))
    return env


def ros_env(
    domain_id: int | None = None,
    base: Mapping[str, str] | None = None,
    install_base: str | os.PathLike[str] | None = None,
) -> dict[str, str]:
    """Environment for a child ROS process.

    Parameters
    ----------
    domain_id : int, optional
        ``ROS_DOMAIN_ID`` to set (0..232); ``None`` keeps the one in ``base``.
    base : mapping, optional
        Starting environment (default ``os.environ``); not modified.
    install_base : path, optional
        colcon install directory (default: :func:`find_install_base`).

    Returns
    -------
    dict
        ``base`` plus ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (unless set),
        ``ROS_DOMAIN_ID``, the venv prefix and workspace on ``AMENT_PREFIX_PATH``
        (and the workspace's ``PYTHONPATH``), ``PYTHONUNBUFFERED=1``.
    """
    env = dict(os.environ if base is None else base)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if domain_id is not None:
        if (
            isinstance(domain_id, bool)
            or not isinstance(domain_id, int)
            or not 0 <= domain_id <= _MAX_DOMAIN_ID
        ):
            raise ValueError(f"domain_id must be an integer in [0, {_MAX_DOMAIN_ID}], got {domain_id!r}")
        env["ROS_DOMAIN_ID"] = str(domain_id)
    # The venv's own ROS packages (rclpy, message packages) stay indexed.
    if (Path(sys.prefix) / "share" / "ament_index").is_dir():
        _append(env, "AMENT_PREFIX_PATH", sys.prefix)
    ws = Path(install_base) if install_base is not None else find_install_base()
    if ws is not None and ws.is_dir():
        env = workspace_env(ws, env)
    env["PYTHONUNBUFFERED"] = "1"
    return env


@contextlib.contextmanager
def _ament_prefix_path(value: str | None) -> Iterator[None]:
    """Temporarily use ``value`` as AMENT_PREFIX_PATH for an ament_index lookup."""
    if value is None:
        yield
        return
    old = os.environ.get("AMENT_PREFIX_PATH")
    os.environ["AMENT_PREFIX_PATH"] = value
    try:
        yield
    finally:
        if old is None:
            del os.environ["AMENT_PREFIX_PATH"]
        else:
            os.environ["AMENT_PREFIX_PATH"] = old


def executable_path(pkg: str, exe: str, ament_prefix_path: str | None = None) -> Path:
    """The file ``ros2 run <pkg> <exe>`` would run: ``<package prefix>/lib/<pkg>/<exe>``.

    Parameters
    ----------
    pkg, exe : str
        Package and executable name.
    ament_prefix_path : str, optional
        Index search path to use instead of ``$AMENT_PREFIX_PATH``.

    Raises
    ------
    ExecutableNotFound
        If the package is not in the ament index, or the executable is
        missing or not executable (message says where it looked).
    """
    with _ament_prefix_path(ament_prefix_path):
        try:
            prefix = Path(get_package_prefix(pkg))
        except (PackageNotFoundError, ValueError, KeyError):
            search = (
                ament_prefix_path if ament_prefix_path is not None else os.environ.get("AMENT_PREFIX_PATH")
            )
            raise ExecutableNotFound(
                f"package '{pkg}' not found in the ament index (AMENT_PREFIX_PATH={search or ''}); "
                "build the workspace with colcon (make setup)"
            ) from None
    lib = prefix / "lib" / pkg
    path = lib / exe
    if not path.is_file():
        available = sorted(p.name for p in lib.iterdir()) if lib.is_dir() else []
        raise ExecutableNotFound(
            f"no executable '{exe}' in {lib} (available: {', '.join(available) or 'none'})"
        )
    if not os.access(path, os.X_OK):
        raise ExecutableNotFound(f"{path} is not executable")
    return path


def ros2_run_command(
    pkg: str, exe: str, params_file: str | os.PathLike[str] | None = None, ros_args: Sequence[str] = ()
) -> str:
    """The ``ros2 run`` command line that does the same on a full ROS 2 install."""
    cmd = ["ros2", "run", pkg, exe, *_ros_arg_tokens(params_file, ros_args)]
    return shlex.join(cmd)


def _ros_arg_tokens(params_file: str | os.PathLike[str] | None, ros_args: Sequence[str]) -> list[str]:
    ros = list(ros_args)
    if ros and ros[0] == "--ros-args":
        ros = ros[1:]
    if params_file is not None:
        ros = ["--params-file", str(params_file), *ros]
    return ["--ros-args", *ros] if ros else []


# -- processes -------------------------------------------------------------------


def group_members(pgid: int) -> list[int]:
    """PIDs of the live processes in process group ``pgid`` (Linux ``/proc``; zombies excluded)."""
    members = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        fields = text.rsplit(")", 1)[-1].split()
        # fields[0] = state, fields[2] = pgrp (see proc(5))
        if len(fields) > 2 and int(fields[2]) == pgid and fields[0] != "Z":
            members.append(int(stat.parent.name))
    return members


class NodeProcess:
    """One node running as a child process in its own process group.

    Attributes
    ----------
    pkg, exe : str
        What was started.
    cmd : list of str
        Command line.
    log_path : pathlib.Path or None
        File receiving the node's stdout and stderr (None: inherited).
    popen : subprocess.Popen
        The process; its pid is also the process-group id.
    """

    def __init__(
        self, pkg: str, exe: str, popen: subprocess.Popen, cmd: list[str], log_path: Path | None
    ) -> None:
        self.pkg, self.exe, self.popen, self.cmd, self.log_path = pkg, exe, popen, cmd, log_path

    def __repr__(self) -> str:
        return f"NodeProcess({self.pkg}/{self.exe}, pid={self.pid}, returncode={self.returncode})"

    @property
    def pid(self) -> int:
        """Process id (and process-group id)."""
        return self.popen.pid

    def _exit_status(self) -> int | None:
        """Exit status if the process has exited, without reaping it (the zombie keeps the group id)."""
        if self.popen.returncode is not None:
            return self.popen.returncode
        try:
            info = os.waitid(os.P_PID, self.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
        except ChildProcessError:
            self.popen.poll()
            return self.popen.returncode
        if info is None or info.si_pid == 0:
            return None
        return info.si_status if info.si_code == os.CLD_EXITED else -info.si_status

    @property
    def alive(self) -> bool:
        """True while the process runs."""
        return self._exit_status() is None

    @property
    def returncode(self) -> int | None:
        """Exit status (negative: killed by that signal), None while running."""
        return self._exit_status()

    def wait(self, timeout: float | None = None) -> int | None:
        """Wait up to ``timeout`` s for the process to exit; its status, or None if still running."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while (status := self._exit_status()) is None:
            if deadline is not None and time.monotonic() >= deadline:
                return None
            time.sleep(0.02)
        return status

    def _signal_group(self, sig: int) -> None:
        if self.pid == os.getpgrp():  # never signal our own group
            raise RuntimeError("refusing to signal the caller's own process group")
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.pid, sig)

    def stop(self, timeout: float = 5.0) -> int:
        """Stop the node: SIGINT, then SIGTERM, then SIGKILL to its group, ``timeout`` s each.

        Any process left in the group after the node exits is killed. Safe to
        call twice.

        Returns
        -------
        int
            The exit status (0 after a clean shutdown, negative for a signal).
        """
        if self.popen.returncode is None:
            for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
                if self._exit_status() is not None:
                    break
                self._signal_group(sig)
                if self.wait(timeout) is not None:
                    break
            # The exited leader is still a zombie, so its group id cannot be
            # reused yet: kill whatever else remains in the group, then reap.
            if group_members(self.pid):
                self._signal_group(signal.SIGKILL)
                deadline = time.monotonic() + timeout
                while group_members(self.pid) and time.monotonic() < deadline:
                    time.sleep(0.02)  # SIGKILL is delivered asynchronously
            self.popen.wait()
        return self.popen.returncode

    def log_text(self) -> str:
        """What the node wrote so far (empty if its output is not logged to a file)."""
        if self.log_path is None or not self.log_path.exists():
            return ""
        return self.log_path.read_text(errors="replace")


def start_node(
    pkg: str,
    exe: str,
    params_file: str | os.PathLike[str] | None = None,
    ros_args: Sequence[str] = (),
    env: Mapping[str, str] | None = None,
    log_path: str | os.PathLike[str] | None = None,
    args: Sequence[str] = (),
    niceness: int = 0,
) -> NodeProcess:
    """Start ``pkg``'s executable ``exe`` in a new session.

    Parameters
    ----------
    pkg, exe : str
        As for ``ros2 run``.
    params_file : path, optional
        ROS parameter YAML (``--ros-args --params-file``); must exist.
    ros_args : sequence of str
        Further tokens after ``--ros-args`` (``-p name:=value``, ``-r ...``).
    env : mapping, optional
        Child environment (default :func:`ros_env`);
        ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` is added unless present.
    log_path : path, optional
        File for the child's stdout and stderr (appended); default: inherited.
    args : sequence of str
        Plain arguments before ``--ros-args``.
    niceness : int
        Added to the child's nice value (0..19) once it runs: a background consumer
        (the recorder) yields the CPU to the control loop on a loaded machine.

    Raises
    ------
    ExecutableNotFound
        If the executable cannot be found (see :func:`executable_path`).
    FileNotFoundError
        If ``params_file`` does not exist.
    """
    if not 0 <= niceness <= 19:
        raise ValueError(f"niceness must be in 0..19, got {niceness}")
    child_env = ros_env() if env is None else dict(env)
    child_env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    child_env.setdefault("PYTHONUNBUFFERED", "1")
    path = executable_path(pkg, exe, child_env.get("AMENT_PREFIX_PATH", ""))
    if params_file is not None and not Path(params_file).is_file():
        raise FileNotFoundError(f"params file {params_file} not found")
    cmd = [str(path), *args, *_ros_arg_tokens(params_file, ros_args)]
    log = Path(log_path) if log_path is not None else None
    out = open(log, "ab") if log is not None else None
    try:
        popen = subprocess.Popen(
            cmd,
            env=child_env,
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT if out is not None else None,
            start_new_session=True,
        )
    finally:
        if out is not None:
            out.close()
    if niceness:
        os.setpriority(os.PRIO_PROCESS, popen.pid, os.getpriority(os.PRIO_PROCESS, popen.pid) + niceness)
    return NodeProcess(pkg, exe, popen, cmd, log)


class NodeGroup:
    """Nodes started together and stopped together (reverse order), whatever happens.

    Examples
    --------
    >>> with NodeGroup(env=ros_env(domain_id=42)) as nodes:   # doctest: +SKIP
    ...     nodes.start("dp_sensors", "gps")
    """

    def __init__(
        self,
        env: Mapping[str, str] | None = None,
        log_dir: str | os.PathLike[str] | None = None,
        stop_timeout: float = 5.0,
    ) -> None:
        self.env = dict(env) if env is not None else ros_env()
        self.log_dir = Path(log_dir) if log_dir is not None else None
        self.stop_timeout = stop_timeout
        self.processes: list[NodeProcess] = []

    def start(self, pkg: str, exe: str, **kwargs: object) -> NodeProcess:
        """:func:`start_node` with this group's env (and ``<log_dir>/<exe>.log``); remembered for stop."""
        kwargs.setdefault("env", self.env)
        if self.log_dir is not None:
            self.log_dir.mkdir(parents=True, exist_ok=True)
            kwargs.setdefault("log_path", self.log_dir / f"{exe}.log")
        proc = start_node(pkg, exe, **kwargs)  # type: ignore[arg-type]
        self.processes.append(proc)
        return proc

    def stop_all(self) -> dict[str, int]:
        """Stop every started node, last started first; returns ``{exe: exit status}``."""
        codes: dict[str, int] = {}
        first_error: BaseException | None = None
        for proc in reversed(self.processes):
            try:
                codes[proc.exe] = proc.stop(self.stop_timeout)
            except BaseException as exc:  # keep stopping the others
                first_error = first_error or exc
        if first_error is not None:
            raise first_error
        return codes

    def __enter__(self) -> NodeGroup:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop_all()


# -- command line ----------------------------------------------------------------


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m dp_runtime.process {run,which} <pkg> <exe> ...``."""
    parser = argparse.ArgumentParser(
        prog="python -m dp_runtime.process",
        description="Start a node the way `ros2 run` does (for ROS installed from PyPI wheels).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="start <pkg> <exe>, stop it on Ctrl-C")
    which = sub.add_parser("which", help="print the executable `ros2 run` would start")
    for p in (run, which):
        p.add_argument("pkg")
        p.add_argument("exe")
    run.add_argument("--params-file", help="ROS parameter YAML")
    run.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID for the node")
    run.add_argument("--log", help="write the node's output to this file")
    run.epilog = "Tokens after `--` go after --ros-args (e.g. -- -p rate_hz:=2.0)."
    argv = list(sys.argv[1:] if argv is None else argv)
    split = argv.index("--") if "--" in argv else len(argv)
    ns = parser.parse_args(argv[:split])
    ns.ros_args = argv[split + 1 :]
    env = ros_env(domain_id=getattr(ns, "domain_id", None))
    try:
        if ns.command == "which":
            print(executable_path(ns.pkg, ns.exe, env.get("AMENT_PREFIX_PATH", "")))
            return 0
        print(
            f"# equivalent: {ros2_run_command(ns.pkg, ns.exe, ns.params_file, ns.ros_args)}", file=sys.stderr
        )
        proc = start_node(ns.pkg, ns.exe, ns.params_file, ns.ros_args, env=env, log_path=ns.log)
    except (ExecutableNotFound, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2

    def on_term(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        status = proc.wait()
    except KeyboardInterrupt:
        status = None
    finally:
        code = proc.stop()
        signal.signal(signal.SIGTERM, previous)
    return code if status is None else status


if __name__ == "__main__":
    sys.exit(main())
