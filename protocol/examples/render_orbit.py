#!/usr/bin/env python3
"""Renders an orbit of one element (or a whole data set) to numbered PNGs through a batch job.

    protocol/examples/render_orbit.py --url http://127.0.0.1:8080 --token TOKEN \\
        --dataset grf64-d5 --element 12 --frames 36 --size 800x600 --out orbit/

Prints the job's progress; writes OUT/frame_00000.png ... atomically (temporary name, rename).
"""
import argparse
import os
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
from de_client import DeClient, DeError  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--token", default=os.environ.get("DE_TOKEN"))
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--element", type=int, action="append", help="element id (repeat for several; default: all)")
    ap.add_argument("--frames", type=int, default=36)
    ap.add_argument("--size", default="800x600")
    ap.add_argument("--shadows", action="store_true")
    ap.add_argument("--ao", type=int, default=0)
    ap.add_argument("--accumulate", type=int, default=1)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    try:
        width, height = (int(v) for v in a.size.split("x"))
    except ValueError:
        ap.error(f"--size: expected WxH, got {a.size!r}")
    client = DeClient(a.url, a.token)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        job = client.submit_job(a.dataset, elements=a.element or "all", width=width, height=height,
                                shadows=a.shadows, ao_samples=a.ao, accumulate=a.accumulate, format="png",
                                orbit={"frames": a.frames})
        final = client.wait_job(job["id"], progress=lambda j: print(
            f"\r{a.dataset}: {j['frames_done']}/{j['frames_total']} frames", end="", flush=True))
        print()
        if final["state"] != "done":
            print(f"job {final['id']} ended {final['state']}: {final['error']}", file=sys.stderr)
            return 1
        for n in range(final["frames_total"]):
            target = out / f"frame_{n:05d}.png"
            tmp = target.with_suffix(".png.tmp")
            tmp.write_bytes(client.job_frame(final["id"], n))
            tmp.replace(target)
        print(f"{final['frames_total']} frames in {out}")
        return 0
    except DeError as e:
        print(f"de-server: {e} (field: {e.field or '-'})", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
