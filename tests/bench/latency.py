#!/usr/bin/env python3
"""Interactive latency and REST throughput of de-server. Reports, never fails on time.

For N concurrent WebSocket clients (default 1, 4, 16), each orbits the helix-sized element at
1024x768 with the paper's lighting (shadows, one AO sample), sending 60 camera events a second
for a fixed time; per N it reports the camera-to-frame latency (p50/p95/p99: from sending a
camera to receiving the frame that answers it), the frames each client receives a second, the
share of cameras coalesced away (never rendered), and the server's render time (frame headers).
Each N runs once per --moving-scales value with no frame-time budget (default 1 and 0.5: moving
frames at full size, and at half width and height), then once per --moving-budgets value
(default 33 ms: the session chooses the moving scale and quality to fit it, up to full size),
reporting the median scale the moving frames came at. With --gap-every K the hand pauses: every
K-th camera comes --gap-ms late (default 40), so refinement starts between cameras and the next
camera finds it running (and stops it). Then POST /render throughput with 1 and 4
concurrent Python clients.

    tests/bench/latency.py [--clients 1,4,16] [--seconds 10] [--rate 60] [--size 1024x768]
                           [--moving-scales 1,0.5] [--moving-budgets 33] [--gap-every 10 --gap-ms 40] [--json]
    tests/bench/latency.py --url http://127.0.0.1:8080 --token T --dataset helix ...   (a running server)

Without --url it starts BUILD_DIR/bin/de-server (BUILD_DIR=build) on a folder holding the
built-in helix scene, on free ports.
"""
import argparse
import contextlib
import json
import math
import os
import pathlib
import statistics
import sys
import threading
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from service_bench import percentile, server_under_test  # noqa: E402

from de_client import DeClient, Frame  # noqa: E402


class Client:
    """One orbiting WebSocket client: a sender at `rate` cameras a second, a receiver of frames."""

    def __init__(self, url, token, dataset, width, height, rate, seconds, index, moving, gaps=(0, 40)):
        # Still frames refine (max_accumulation 2) when the hand pauses; without pauses it never does.
        self.session = DeClient(url, token, timeout=30).open_session(
            dataset=dataset, width=width, height=height, shadows=True, ao_samples=1,
            max_accumulation=2 if gaps[0] else 1, **moving)
        self.rate, self.seconds, self.index, self.width = rate, seconds, index, width
        self.gap_every, self.gap_s = gaps[0], gaps[1] / 1000
        self.sent = {}  # seq → send time
        self.latencies, self.render_ms, self.encode_ms, self.scales = [], [], [], []
        self.frames = 0
        self.done = threading.Event()

    def camera(self, seq):
        """Camera number `seq` of the orbit."""
        a = 2 * math.pi * (seq / (self.rate * 4.0)) + self.index  # a turn every 4 s
        return {"position": [90 * math.cos(a), 90 * math.sin(a), 30], "target": [0, 0, 15], "up": [0, 0, 1], "fovy": 45}

    def send_loop(self):
        """Sends `rate` cameras a second for `seconds`, noting when each went."""
        start = time.perf_counter()
        seq = 0
        late = 0.0  # the pauses so far
        while True:
            now = time.perf_counter()
            if now - start >= self.seconds:
                break
            seq += 1
            self.sent[seq] = time.perf_counter()
            self.session.send_camera(self.camera(seq), seq)
            if self.gap_every and seq % self.gap_every == 0:
                late += self.gap_s
            next_at = start + late + seq / self.rate
            time.sleep(max(0.0, next_at - time.perf_counter()))
        self.last_seq = seq
        self.done.set()

    def receive_loop(self):
        """Takes frames, noting each answered camera's latency and render time, until the last one."""
        while True:
            try:
                message = self.session.receive(timeout=2.0)
            except TimeoutError:
                if self.done.is_set():
                    return
                continue
            t = time.perf_counter()
            if not isinstance(message, Frame):
                continue
            header = message.header
            seq = header["seq"]
            if seq in self.sent and header["accumulated"] <= 1:  # the answer, not a refinement of it
                self.latencies.append((t - self.sent.pop(seq)) * 1000)
                self.render_ms.append(header["render_ms"])
                self.encode_ms.append(header["encode_ms"])
                self.scales.append(header["width"] / self.width)
                self.frames += 1
            if self.done.is_set() and seq == getattr(self, "last_seq", -1):
                return

    def close(self):
        """Closes the session."""
        self.session.close()


def interactive(url, token, dataset, n, width, height, rate, seconds, moving, gaps):
    """N clients orbiting at once (session settings `moving`: moving_scale, moving_budget_ms;
    `gaps`: every how many cameras the hand pauses, for how many ms): latency
    quantiles, frames a second, coalesced share, render and encoding time, moving frames' scale."""
    clients = [Client(url, token, dataset, width, height, rate, seconds, i, moving, gaps) for i in range(n)]
    threads = []
    for c in clients:
        threads += [threading.Thread(target=c.receive_loop), threading.Thread(target=c.send_loop)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for c in clients:
        c.close()
    lat = [v for c in clients for v in c.latencies]
    sent = sum(c.last_seq for c in clients)
    answered = sum(c.frames for c in clients)
    render = [v for c in clients for v in c.render_ms]
    encode = [v for c in clients for v in c.encode_ms]
    scales = [v for c in clients for v in c.scales]
    return {"clients": n, **moving, "cameras_sent": sent, "frames_received": answered,
            "latency_ms": {"p50": percentile(lat, 0.5), "p95": percentile(lat, 0.95), "p99": percentile(lat, 0.99)},
            "frames_per_second_per_client": answered / n / seconds,
            "coalesced_ratio": 1 - answered / sent if sent else float("nan"),
            "render_ms_median": statistics.median(render) if render else float("nan"),
            "encode_ms_median": statistics.median(encode) if encode else float("nan"),
            "frame_scale_median": statistics.median(scales) if scales else float("nan")}


def rest_throughput(url, token, dataset, concurrency, width, height, seconds):
    """POST /render with `concurrency` clients for `seconds`: requests a second and latency."""
    lat = []
    lock = threading.Lock()
    stop = time.perf_counter() + seconds

    def loop():
        client = DeClient(url, token, timeout=60)
        while time.perf_counter() < stop:
            t0 = time.perf_counter()
            client.render(dataset, width=width, height=height, shadows=True, ao_samples=1)
            with lock:
                lat.append((time.perf_counter() - t0) * 1000)

    t_start = time.perf_counter()
    threads = [threading.Thread(target=loop) for _ in range(concurrency)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.perf_counter() - t_start
    return {"concurrency": concurrency, "requests": len(lat), "requests_per_second": len(lat) / elapsed,
            "latency_ms": {"p50": percentile(lat, 0.5), "p95": percentile(lat, 0.95)}}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url")
    ap.add_argument("--token", default=os.environ.get("DE_TOKEN", ""))
    ap.add_argument("--dataset", default="helix")
    ap.add_argument("--clients", default="1,4,16")
    ap.add_argument("--seconds", type=float, default=10)
    ap.add_argument("--rate", type=float, default=60)
    ap.add_argument("--size", default="1024x768")
    ap.add_argument("--moving-scales", default="1,0.5", help="moving_scale of the sessions without a budget, one run each")
    ap.add_argument("--moving-budgets", default="33", help="moving_budget_ms of the sessions (moving_scale 1), one run each")
    ap.add_argument("--gap-every", type=int, default=0, help="every K-th camera comes late (0: never)")
    ap.add_argument("--gap-ms", type=float, default=40)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    width, height = (int(v) for v in a.size.split("x"))
    with contextlib.ExitStack() as stack:
        url, token = a.url, a.token
        if not url:
            _, url, token = stack.enter_context(server_under_test())
        report = {"size": [width, height], "rate": a.rate, "seconds": a.seconds, "dataset": a.dataset,
                  "cores": os.cpu_count(), "interactive": [], "rest": []}
        runs = [{"moving_scale": float(v), "moving_budget_ms": 0} for v in a.moving_scales.split(",") if v]
        runs += [{"moving_scale": 1.0, "moving_budget_ms": float(v)} for v in a.moving_budgets.split(",") if v]
        gaps = (a.gap_every, a.gap_ms)
        report["gaps"] = {"every": a.gap_every, "ms": a.gap_ms}
        for moving in runs:
            for n in (int(v) for v in a.clients.split(",")):
                r = interactive(url, token, a.dataset, n, width, height, a.rate, a.seconds, moving, gaps)
                report["interactive"].append(r)
                if not a.json:
                    mode = (f"budget {moving['moving_budget_ms']:3.0f} ms (scale {r['frame_scale_median']:4.2f})" if moving["moving_budget_ms"]
                            else f"moving_scale {moving['moving_scale']:4.2f}")
                    print(f"{mode}, {n:3d} client(s): latency p50 {r['latency_ms']['p50']:7.1f} "
                          f"p95 {r['latency_ms']['p95']:7.1f} p99 {r['latency_ms']['p99']:7.1f} ms; "
                          f"{r['frames_per_second_per_client']:5.1f} frames/s/client; coalesced {100 * r['coalesced_ratio']:5.1f}%; "
                          f"render median {r['render_ms_median']:.1f} ms, encoding {r['encode_ms_median']:.1f} ms", flush=True)
        for c in (1, 4):
            r = rest_throughput(url, token, a.dataset, c, width, height, a.seconds)
            report["rest"].append(r)
            if not a.json:
                print(f"POST /render x{c}: {r['requests_per_second']:6.1f} req/s, latency p50 {r['latency_ms']['p50']:.1f} "
                      f"p95 {r['latency_ms']['p95']:.1f} ms", flush=True)
        # The target: one client's p50 within one full-size render time (moving_scale 1) + 10 ms.
        full = next((r for r in report["interactive"]
                     if r["clients"] == 1 and r["moving_scale"] == 1 and not r["moving_budget_ms"]), None)
        if full:
            bound = full["render_ms_median"] + 10
            report["target_one_client"] = {"render_ms": full["render_ms_median"], "bound_ms": bound, "runs": [
                {"moving_scale": r["moving_scale"], "moving_budget_ms": r["moving_budget_ms"], "p50_ms": r["latency_ms"]["p50"],
                 "met": r["latency_ms"]["p50"] <= bound}
                for r in report["interactive"] if r["clients"] == 1]}
            if not a.json:
                for run in report["target_one_client"]["runs"]:
                    print(f"target (1 client, moving_scale {run['moving_scale']}, budget {run['moving_budget_ms']:.0f} ms): "
                          f"p50 {run['p50_ms']:.1f} ms <= "
                          f"full render {full['render_ms_median']:.1f} + 10 ms: {'met' if run['met'] else 'not met'}")
        if a.json:
            print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
