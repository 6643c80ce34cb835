#!/usr/bin/env python3
"""Soak test of de-server: sessions, REST renders and batch jobs together for a bounded time,
reporting the server's memory and the latencies over time. Reports, never fails on time.

16 WebSocket sessions orbit the population scene (cameras at --rate a second, frames read as
they come), one client renders it over REST in a loop, and one runs small orbit jobs one after
another (submit, wait, fetch a frame, delete). Every --sample seconds a row: the server's
resident memory (VmRSS), camera-to-frame latency p50/p95 of the sessions, REST latency p50, and
the jobs finished. At the end: memory growth from the first third of the run (after warm-up) to
the last third, judged flat below --flat-percent.

    tests/bench/soak.py [--minutes 10] [--sessions 16] [--rate 20] [--size 640x480] [--sample 10] [--json]

It starts BUILD_DIR/bin/de-server (BUILD_DIR=build) on free ports over the built-in population
and helix scenes; every loop stops by itself at the end of the run.
"""
import argparse
import json
import math
import pathlib
import statistics
import sys
import threading
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from service_bench import percentile, server_under_test  # noqa: E402

from de_client import DeClient, DeError, Frame, SessionClosed  # noqa: E402


class Window:
    """Samples (time, value) from many threads, taken out per sampling window."""

    def __init__(self):
        self.lock = threading.Lock()
        self.values = []

    def add(self, v):
        with self.lock:
            self.values.append(v)

    def take(self):
        with self.lock:
            out, self.values = self.values, []
        return out


def resident_mb(pid):
    """The process's resident memory in MB, from /proc."""
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def session_loop(url, token, index, width, height, rate, stop, latencies, errors):
    """One orbiting session until `stop`: cameras at `rate`, latency of each answered camera."""
    try:
        session = DeClient(url, token, timeout=30).open_session(
            dataset="population", width=width, height=height, shadows=True, ao_samples=1, max_accumulation=4)
    except (DeError, OSError) as e:
        errors.add(f"session {index}: {e}")
        return
    sent = {}
    done = threading.Event()

    def receive():
        while not done.is_set():
            try:
                message = session.receive(timeout=1.0)
            except TimeoutError:
                continue
            except (SessionClosed, OSError):
                return
            if isinstance(message, Frame) and message.header["seq"] in sent:
                latencies.add((time.perf_counter() - sent.pop(message.header["seq"])) * 1000)

    receiver = threading.Thread(target=receive, daemon=True)
    receiver.start()
    seq = 0
    start = time.perf_counter()
    while time.perf_counter() < stop:
        seq += 1
        a = 2 * math.pi * seq / (rate * 8) + index
        sent[seq] = time.perf_counter()
        try:
            session.send_camera({"position": [64 + 220 * math.cos(a), 64 + 220 * math.sin(a), 120],
                                 "target": [64, 64, 64], "up": [0, 0, 1], "fovy": 45}, seq)
        except OSError as e:
            errors.add(f"session {index}: {e}")
            break
        time.sleep(max(0.0, start + seq / rate - time.perf_counter()))
    done.set()
    receiver.join(timeout=5)
    session.close()


def rest_loop(url, token, stop, latencies, errors):
    """POST /render of the population in a loop until `stop`."""
    client = DeClient(url, token, timeout=120)
    while time.perf_counter() < stop:
        t0 = time.perf_counter()
        try:
            client.render("population", width=320, height=240, shadows=True, ao_samples=1)
            latencies.add((time.perf_counter() - t0) * 1000)
        except (DeError, OSError) as e:
            errors.add(f"render: {e}")
            time.sleep(1)


def job_loop(url, token, stop, finished, errors):
    """Small orbit jobs one after another until `stop`: submit, wait, fetch a frame, delete."""
    client = DeClient(url, token, timeout=120)
    while time.perf_counter() < stop:
        try:
            job = client.submit_job("helix", orbit={"frames": 8}, width=160, height=120)
            state = client.wait_job(job["id"], timeout=max(1.0, stop - time.perf_counter() + 60))
            if state["state"] == "done":
                client.job_frame(job["id"], 0)
            client.cancel_job(job["id"])  # a finished job is deleted with its files
            finished.add(state["state"])
        except (DeError, OSError, TimeoutError) as e:
            errors.add(f"job: {e}")
            time.sleep(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10)
    ap.add_argument("--sessions", type=int, default=16)
    ap.add_argument("--rate", type=float, default=20, help="cameras a second per session")
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--sample", type=float, default=10, help="seconds per report row")
    ap.add_argument("--flat-percent", type=float, default=5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    width, height = (int(v) for v in a.size.split("x"))
    seconds = 60 * a.minutes
    with server_under_test(("population", "helix"), "--max-sessions", str(a.sessions + 4)) as (proc, url, token):
        session_ms, rest_ms, jobs, errors = Window(), Window(), Window(), Window()
        stop = time.perf_counter() + seconds
        threads = [threading.Thread(target=session_loop, args=(url, token, i, width, height, a.rate, stop, session_ms, errors),
                                    daemon=True) for i in range(a.sessions)]
        threads += [threading.Thread(target=rest_loop, args=(url, token, stop, rest_ms, errors), daemon=True),
                    threading.Thread(target=job_loop, args=(url, token, stop, jobs, errors), daemon=True)]
        for t in threads:
            t.start()
        rows, all_errors = [], []
        t_start = time.perf_counter()
        while time.perf_counter() < stop:
            time.sleep(min(a.sample, max(0.0, stop - time.perf_counter())))
            s, r, j, e = session_ms.take(), rest_ms.take(), jobs.take(), errors.take()
            all_errors += e
            row = {"t_s": round(time.perf_counter() - t_start, 1), "rss_mb": resident_mb(proc.pid),
                   "session_frames": len(s), "session_p50_ms": percentile(s, 0.5), "session_p95_ms": percentile(s, 0.95),
                   "rest_renders": len(r), "rest_p50_ms": percentile(r, 0.5), "jobs_done": j.count("done"),
                   "errors": len(e)}
            rows.append(row)
            if not a.json:
                print(f"{row['t_s']:7.1f} s  rss {row['rss_mb']:7.1f} MB  sessions {row['session_frames']:5d} frames "
                      f"p50 {row['session_p50_ms']:7.1f} p95 {row['session_p95_ms']:7.1f} ms  rest {row['rest_renders']:3d} "
                      f"p50 {row['rest_p50_ms']:7.1f} ms  jobs {row['jobs_done']:2d}  errors {row['errors']}", flush=True)
        for t in threads:
            t.join(timeout=60)
        third = max(1, len(rows) // 3)
        early = statistics.median(r["rss_mb"] for r in rows[:third])
        late = statistics.median(r["rss_mb"] for r in rows[-third:])
        growth = 100 * (late - early) / early if early > 0 else float("nan")
        report = {"seconds": seconds, "sessions": a.sessions, "rate": a.rate, "size": [width, height], "rows": rows,
                  "rss_early_mb": early, "rss_late_mb": late, "rss_growth_percent": growth,
                  "memory_flat": growth < a.flat_percent, "errors": all_errors[:20], "error_count": len(all_errors)}
        if a.json:
            print(json.dumps(report, indent=2))
        else:
            print(f"memory: {early:.1f} MB early, {late:.1f} MB late: {growth:+.1f}% "
                  f"({'flat' if report['memory_flat'] else 'growing'}); {len(all_errors)} errors"
                  + (f", e.g. {all_errors[0]}" if all_errors else ""))


if __name__ == "__main__":
    main()
