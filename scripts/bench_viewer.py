#!/usr/bin/env python3
"""What the live viewer costs: `graspflow bench` of a graph without the
viewer, then with it and a client connected that subscribes to every
channel and reads everything (a Foxglove WebSocket client on the standard
library's sockets, so the client itself costs almost nothing). Prints both
medians, their ratio, and what the client received (overlays per second).

    python3 scripts/bench_viewer.py [GRAPH] [--cli build/apps/graspflow] [--frames 600] [--repeat 3] [--rounds 5]

Both runs are unpaced (as fast as the graph goes), so the overlay rate is
the viewer's cap (--view-fps, 30) and the throughput is the graph's.
"""
import argparse
import json
import os
import re
import socket
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "browser"))
from test_viewer import WebSocket  # noqa: E402


def bench(cli, graph, frames, repeat, extra):
    # source.frames: the simulator's approach stretched over that many frames
    # (--frames alone stops at the scene's own 120).
    cmd = [cli, "--log-level", "warn", "bench", graph, "--set", f"source.frames={frames}", "--threads", "2",
           "--repeat", str(repeat), "--set", "overlay.enabled=false", "--set", "results.enabled=false"] + extra
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def median_fps(out):
    for line in out.splitlines():
        m = re.match(r"\s*2\s+\d+\s+([\d.]+)", line)
        if m:
            return float(m.group(1))
    raise RuntimeError("no 2-thread row in:\n" + out)


class Client(threading.Thread):
    def __init__(self, url, only):
        super().__init__(daemon=True)
        self.only = only
        self.url, self.counts, self.bytes, self.first, self.last = url, {}, 0, None, None

    def run(self):
        ws = WebSocket(self.url, subprotocol="foxglove.websocket.v1")
        topics = {}
        try:
            while True:
                kind, data = ws.recv_any()
                if kind == "text":
                    msg = json.loads(data)
                    if msg.get("op") == "advertise":
                        subs = [{"id": c["id"], "channelId": c["id"]} for c in msg["channels"]
                                if not self.only or c["topic"] in self.only]
                        topics = {c["id"]: c["topic"] for c in msg["channels"]}
                        ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                elif kind == "binary":
                    topic = topics.get(int.from_bytes(data[1:5], "little"), "?")
                    self.counts[topic] = self.counts.get(topic, 0) + 1
                    self.bytes += len(data)
                    now = time.time()
                    if topic == "/graspflow/overlay":
                        self.first = self.first or now
                        self.last = now
                else:
                    return
        except (RuntimeError, OSError):
            return


def main():
    p = argparse.ArgumentParser()
    p.add_argument("graph", nargs="?", default="graphs/paper.yaml")
    p.add_argument("--cli", default="build/apps/graspflow")
    p.add_argument("--frames", type=int, default=600)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--topics", nargs="*", default=[], help="subscribe to these only (default: every channel)")
    a = p.parse_args()
    # Alternated rounds, so that a slow spell of the machine hits both sides.
    without, with_view = [], []
    client = None
    for _ in range(a.rounds):
        out, _ = bench(a.cli, a.graph, a.frames, a.repeat, []).communicate()
        without.append(median_fps(out))
        viewed = bench(a.cli, a.graph, a.frames, a.repeat, ["--view", "0", "--view-wait", "30"])
        url = None
        for line in viewed.stderr:
            if line.startswith("viewer: http://"):
                url = line.split(" ", 1)[1].strip().replace("http://", "ws://")
                break
        if not url:
            sys.exit("no viewer line")
        client = Client(url, a.topics)
        client.start()
        out, _ = viewed.communicate()
        client.join(timeout=5)
        with_view.append(median_fps(out))
    # Each round's pair ran back to back: their ratio is the viewer's cost
    # with the machine's slow and fast spells cancelled.
    ratios = sorted(v / w for v, w in zip(with_view, without))
    without.sort()
    with_view.sort()
    span = (client.last or 0) - (client.first or 0)
    overlays = client.counts.get("/graspflow/overlay", 0)
    w, v = without[len(without) // 2], with_view[len(with_view) // 2]
    client_cpu = time.process_time()
    print(f"graph {a.graph}, {a.frames} frames, {a.rounds} rounds of {a.repeat} runs each side, 2 threads")
    print(f"frames/s without the viewer: median {w:.1f} (rounds: {', '.join(f'{x:.0f}' for x in without)})")
    print(f"frames/s with the viewer and a client: median {v:.1f} (rounds: "
          f"{', '.join(f'{x:.0f}' for x in with_view)})")
    print(f"with / without, per round: median {100 * (ratios[len(ratios) // 2] - 1):+.1f} % "
          f"(rounds: {', '.join(f'{100 * (r - 1):+.1f}' for r in ratios)})")
    print(f"client (last round) received: {client.counts}, {client.bytes / 1e6:.1f} MB; overlays "
          f"{overlays / span if span > 0 else 0:.1f} per second while the runs went on; the client's CPU "
          f"time: {client_cpu:.1f} s in all rounds")


if __name__ == "__main__":
    main()
