#!/usr/bin/env python3
"""What the user sees in a real browser while dragging: Chromium (Playwright) on the web client,
synthetic pointer drags over the helix (shadows, one AO sample), and for each input event the
time until the view shows a changed image for it (the re-projected newest frame, or a frame)
and until the true frame for that camera (or a newer one) is shown. Reports p50/p95 over every
input event (at least --events), with 1, 4 and 16 clients (the others are latency.py's
orbiting WebSocket clients), with reprojection on and off. Reports, never fails on time.

    tests/bench/browser_latency.py [--clients 1,4,16] [--events 320] [--viewport 1690x800] [--json]

Starts BUILD_DIR/bin/de-server (BUILD_DIR=build) over the built-in helix on free ports. Here the
browser shares the server's two cores, which it would not on a user's own machine: Chromium's
WebGL runs in software (SwiftShader) and its GPU process runs at a raised priority, so the
re-projected runs also measure the browser's work slowing the server's frames (render_ms).
"""
import argparse
import contextlib
import json
import os
import pathlib
import statistics
import sys
import threading

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from playwright.sync_api import sync_playwright  # noqa: E402
from service_bench import percentile, server_under_test  # noqa: E402

from latency import Client  # noqa: E402

# Records, in the page's clock, each pointer move while a button is down, each camera message
# and each drawing of the view (live_view.js announces the last two).
RECORDER = """
window.__lat = { inputs: [], cameras: [], draws: [] };
document.addEventListener('DOMContentLoaded', () => {
  const c = document.querySelector('#view');
  c.addEventListener('pointermove', (e) => { if (e.buttons) __lat.inputs.push(e.timeStamp); });
  c.addEventListener('camerasent', (e) => __lat.cameras.push([performance.now(), e.detail.seq]));
  c.addEventListener('viewdrawn', (e) => __lat.draws.push([performance.now(), e.detail.kind, e.detail.seq,
                                                           e.detail.render_ms || 0]));
});
"""


def latencies(rec):
    """Per input: ms until something new is shown for it, and until its true frame is."""
    shown, true = [], []
    cameras, draws = rec["cameras"], rec["draws"]
    for t in rec["inputs"]:
        cam = next((c for c in cameras if c[0] >= t), None)  # the camera message that carries it
        if not cam:
            continue
        seq = cam[1]
        first = next((d for d in draws if d[0] >= cam[0] and d[2] >= seq), None)
        frame = next((d for d in draws if d[0] >= cam[0] and d[1] == "frame" and d[2] >= seq), None)
        if first:
            shown.append(first[0] - t)
        if frame:
            true.append(frame[0] - t)
    return shown, true


def run(browser, url, token, n, events, viewport, reproject):
    """One run: n − 1 orbiting WebSocket clients and the browser dragging for `events` moves."""
    width, height = viewport
    others = [Client(url, token, "helix", 1024, 768, 60, 3600, i + 1, {"moving_budget_ms": 33}) for i in range(n - 1)]
    threads = []
    for c in others:
        threads += [threading.Thread(target=c.receive_loop, daemon=True), threading.Thread(target=c.send_loop, daemon=True)]
    for t in threads:
        t.start()
    try:
        context = browser.new_context(viewport={"width": width, "height": height})
        page = context.new_page()
        page.add_init_script(RECORDER)
        page.goto(f"{url}/?token={token}#ds=helix")
        page.wait_for_function("Number(document.querySelector('#view').dataset.frames || 0) > 0", timeout=30000)
        page.check("#shadows")
        if not reproject:
            page.uncheck("#reproject")
        page.wait_for_timeout(1500)
        size = page.evaluate("[document.querySelector('#view').width, document.querySelector('#view').height]")
        page.evaluate("__lat.inputs.length = 0; __lat.cameras.length = 0; __lat.draws.length = 0")
        box = page.locator("#view").bounding_box()
        cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        done = 0
        while done < events:  # drags of 80 moves at about 60 a second, a pause between them
            page.mouse.move(cx - 200, cy)
            page.mouse.down()
            for i in range(80):
                page.mouse.move(cx - 200 + 5 * i, cy + 30 * ((i % 20) / 20 - 0.5))
                page.wait_for_timeout(16)
            page.mouse.up()
            done += 80
            page.wait_for_timeout(400)
        page.wait_for_timeout(1000)
        rec = page.evaluate("__lat")
        context.close()
    finally:
        for c in others:
            c.seconds = 0  # the send loops end; their sessions close
        for t in threads:
            t.join(timeout=10)
        for c in others:
            c.close()
    shown, true = latencies(rec)
    renders = [d[3] for d in rec["draws"] if d[1] == "frame" and d[3] > 0]
    return {"clients": n, "reproject": reproject, "canvas": size, "inputs": len(rec["inputs"]),
            "shown_ms": {"p50": percentile(shown, 0.5), "p95": percentile(shown, 0.95), "p99": percentile(shown, 0.99)},
            "true_frame_ms": {"p50": percentile(true, 0.5), "p95": percentile(true, 0.95), "p99": percentile(true, 0.99)},
            "render_ms_median": statistics.median(renders) if renders else float("nan"),
            "reprojected_draws": sum(1 for d in rec["draws"] if d[1] == "reprojected"),
            "frames": sum(1 for d in rec["draws"] if d[1] == "frame")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clients", default="1,4,16")
    ap.add_argument("--events", type=int, default=320)
    ap.add_argument("--viewport", default="1690x800", help="browser window (the view canvas is what the two panels leave: 1000 px wide by default)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    viewport = tuple(int(v) for v in a.viewport.split("x"))
    report = {"cores": os.cpu_count(), "events": a.events, "runs": []}
    with contextlib.ExitStack() as stack:
        _, url, token = stack.enter_context(server_under_test())
        p = stack.enter_context(sync_playwright())
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=["--no-sandbox"])
        stack.callback(browser.close)
        for reproject in (False, True):
            for n in (int(v) for v in a.clients.split(",")):
                r = run(browser, url, token, n, a.events, viewport, reproject)
                report["runs"].append(r)
                if not a.json:
                    print(f"reprojection {'on ' if reproject else 'off'}, {n:2d} client(s), canvas {r['canvas'][0]}x{r['canvas'][1]}, "
                          f"{r['inputs']} inputs: shown p50 {r['shown_ms']['p50']:6.1f} p95 {r['shown_ms']['p95']:6.1f} ms; "
                          f"true frame p50 {r['true_frame_ms']['p50']:6.1f} p95 {r['true_frame_ms']['p95']:6.1f} "
                          f"p99 {r['true_frame_ms']['p99']:6.1f} ms; render median {r['render_ms_median']:.1f} ms; "
                          f"{r['frames']} frames, {r['reprojected_draws']} re-projected", flush=True)
    if a.json:
        print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
