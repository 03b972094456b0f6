"""Benchmark: what the live view costs: the foxglove_bridge's CPU and the graph's max_rtf.

Runs bench/graph_rtf.py's ladder (exp6, same pass criteria) twice: without the
bridge, and with ``foxglove_bridge`` in the graph and a WebSocket client on
loopback subscribed to every channel it advertises (what the Foxglove app does
with the layout open). CPU % of the bridge process (user + system time over the
rung's wall time, from /proc) is reported per rung.

Writes bench/results/foxglove_cost.json.

    .venv/bin/python bench/foxglove_cost.py [--ladder 10,20,30,40] [--duration 120]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT))

import graph_rtf  # noqa: E402
import websockets  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def _cpu_s(pid: int) -> float | None:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / TICK  # utime + stime


class _Client:
    """Subscribes to every advertised channel; samples the bridge's CPU time while it runs."""

    def __init__(self, port: int) -> None:
        self.port, self.pid = port, None
        self.messages = 0
        self.samples: list[tuple[float, float]] = []  # (wall, cpu s)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=lambda: asyncio.run(self._run()), daemon=True)

    def started(self, pids: dict[str, int]) -> None:
        self.pid = pids.get("foxglove_bridge")
        self.thread.start()

    async def _run(self) -> None:
        while not self.stop.is_set():
            try:
                async with websockets.connect(
                    f"ws://127.0.0.1:{self.port}", subprotocols=["foxglove.sdk.v1", "foxglove.websocket.v1"]
                ) as ws:
                    subscribed: set[int] = set()
                    while not self.stop.is_set():
                        try:
                            frame = await asyncio.wait_for(ws.recv(), timeout=0.5)
                        except TimeoutError:
                            frame = None
                        if isinstance(frame, str):
                            msg = json.loads(frame)
                            if msg.get("op") == "advertise":
                                new = [c["id"] for c in msg["channels"] if c["id"] not in subscribed]
                                subscribed.update(new)
                                subs = [{"id": cid, "channelId": cid} for cid in new]
                                await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                        elif frame is not None:
                            self.messages += 1
                        cpu = _cpu_s(self.pid) if self.pid else None
                        if cpu is not None:
                            self.samples.append((time.monotonic(), cpu))
            except OSError:
                await asyncio.sleep(0.2)  # not listening yet
            except websockets.ConnectionClosed:
                return  # the bridge stopped with the graph

    def cpu_percent(self) -> float | None:
        if len(self.samples) < 2:
            return None
        (w0, c0), (w1, c1) = self.samples[0], self.samples[-1]
        return 100.0 * (c1 - c0) / max(1e-9, w1 - w0)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ladder(rtfs: list[float], duration: float, bridge: bool) -> list[dict]:
    out = []
    for rtf in rtfs:
        if bridge:
            port = _free_port()
            client = _Client(port)
            try:
                r = graph_rtf.rung(rtf, duration, foxglove_port=port, on_start=client.started)
            finally:
                client.stop.set()
                if client.thread.is_alive():
                    client.thread.join(5.0)
            r["bridge_cpu_percent"] = client.cpu_percent()
            r["client_messages"] = client.messages
        else:
            r = graph_rtf.rung(rtf, duration)
        out.append(r)
        if not r["pass"]:
            break
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ladder", default="10,20,30,40")
    p.add_argument("--duration", type=float, default=120.0)
    p.add_argument("--out", type=Path, default=ROOT / "results" / "foxglove_cost.json")
    a = p.parse_args()
    rtfs = [float(x) for x in a.ladder.split(",")]
    result = {
        "scenario": graph_rtf.SCENARIO.stem,
        "duration_s_per_rung": a.duration,
        "load_average_at_start": os.getloadavg(),
    }
    for key, bridge in (("without_bridge", False), ("with_bridge", True)):
        rungs = ladder(rtfs, a.duration, bridge)
        passed = [r["rtf"] for r in rungs if r["pass"]]
        result[key] = {"max_rtf": max(passed) if passed else 0.0, "rungs": rungs}
    with_b = result["with_bridge"]["rungs"]
    at10 = next((r for r in with_b if r["rtf"] == 10.0), with_b[0])
    result["bridge_cpu_percent_at_rtf_10"] = at10.get("bridge_cpu_percent")
    result["load_average_at_end"] = os.getloadavg()
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(result, indent=2) + "\n")
    summary = {
        "max_rtf_without": result["without_bridge"]["max_rtf"],
        "max_rtf_with": result["with_bridge"]["max_rtf"],
        "bridge_cpu_percent_at_rtf_10": result["bridge_cpu_percent_at_rtf_10"],
    }
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
