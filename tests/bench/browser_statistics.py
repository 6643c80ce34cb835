#!/usr/bin/env python3
"""How long the statistics of a paper-scale population take to reach the page: Chromium
(Playwright) opens the web client on a random population of --count elements (default 20,000),
and for each of --runs page loads the statistics panel reports the time from asking the server
(GET /element-statistics) to the plot drawn, with its points and marginal histograms. Also the
answer's size and the time of that request alone (Python's requests), and of the paged listing
it replaces (GET /elements, 10,000 a page). Reports medians; never fails on time.

    tests/bench/browser_statistics.py [--count 20000] [--runs 7] [--json]

Starts BUILD_DIR/bin/de-server (BUILD_DIR=build) on free ports, with the page's modules from
BUILD_DIR/web-vendor (deploy/setup.sh).
"""
import argparse
import contextlib
import json
import os
import pathlib
import statistics
import sys
import time

import requests

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from playwright.sync_api import sync_playwright  # noqa: E402
from service_bench import server_under_test  # noqa: E402


def timed_get(url, token, path, params=None):
    t0 = time.perf_counter()
    r = requests.get(url + path, headers={"Authorization": f"Bearer {token}"}, params=params)
    r.raise_for_status()
    return (time.perf_counter() - t0) * 1000, len(r.content), r.json()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=20000)
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    name = f"population{a.count}"
    with contextlib.ExitStack() as stack:
        _, url, token = stack.enter_context(server_under_test(((name, ["population", "--count", str(a.count)]),)))
        requests_ms, listing_ms = [], []
        for _ in range(a.runs):
            ms, size, body = timed_get(url, token, f"/api/v1/datasets/{name}/element-statistics")
            requests_ms.append(ms)
            t = 0.0
            for offset in range(0, a.count, 10000):
                t += timed_get(url, token, f"/api/v1/datasets/{name}/elements", {"limit": 10000, "offset": offset})[0]
            listing_ms.append(t)
        assert body["total"] == a.count
        page_ms, draw_count = [], None
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True, args=["--no-sandbox"])
            for _ in range(a.runs):
                page = browser.new_page(viewport={"width": 1400, "height": 800})
                page.goto(f"{url}/?token={token}#ds={name}")
                page.wait_for_selector("#stats-plot[data-count]", timeout=60000)
                page_ms.append(float(page.get_attribute("#stats-plot", "data-load-ms")))
                draw_count = int(page.get_attribute("#stats-plot", "data-count"))
                page.close()
            browser.close()
        report = {"elements": a.count, "runs": a.runs, "cores": os.cpu_count(), "answer_bytes": size,
                  "request_ms_median": statistics.median(requests_ms),
                  "paged_listing_ms_median": statistics.median(listing_ms),
                  "page_fetch_and_draw_ms_median": statistics.median(page_ms),
                  "page_fetch_and_draw_ms": page_ms, "points_drawn": draw_count}
        if a.json:
            print(json.dumps(report, indent=2))
        else:
            print(f"{a.count} elements: GET /element-statistics {size / 1e6:.2f} MB in {report['request_ms_median']:.0f} ms "
                  f"(the paged listing: {report['paged_listing_ms_median']:.0f} ms); in the page, fetch to plot drawn "
                  f"{report['page_fetch_and_draw_ms_median']:.0f} ms (median of {a.runs}; "
                  f"{min(page_ms):.0f}–{max(page_ms):.0f})")


if __name__ == "__main__":
    main()
