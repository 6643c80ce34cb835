#!/usr/bin/env python3
"""A population of millions (ARCHITECTURE.md, "What a frame costs"): a synthetic population of
DE-like elements (`de-scene make population`, 10⁶ by default: some 12.5 M samples, 24 M
tubelets) rendered by `de-render --bench` as tubelets in leaves of 1 and of 8 and as Embree's
round curves on the same centre lines, in one process. Per geometry: build time (tubelets and
BVH), bytes (Embree's and ours) per tubelet or curve segment, the frame at 1024×768 with
shadows and one AO sample (the paper's protocol) and without either (primary rays only), both
as medians of interleaved orbits and as ratios to the curves, and the callbacks and kernel calls
per ray kind. Also the process's peak memory with all scenes held at once. Writes
BUILD_DIR/bench/population-COUNT.json and prints a table. Reports, never fails on time.

The 10⁶ population takes about 8 s to make (a 470 MB file, kept for the next run), each
tubelet scene about 45 s to build on 2 cores, and the three scenes some 16 GB at once.

    tests/bench/population_bench.py [--count 1000000] [--seed 1] [--leaf-tubelets 1,8]
                                    [--warmup 2 --frames 10 --repeats 3] [--size 1024x768] [--json]
                                                                          (BUILD_DIR=build)
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
CPU = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), "?")


def population_file(build_dir: pathlib.Path, count: int, seed: int) -> pathlib.Path:
    """The population's .dee file, made once (written beside, then renamed by de-scene)."""
    path = build_dir / "bench" / f"population{count}-s{seed}.dee"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run([str(build_dir / "bin" / "de-scene"), "make", "population", "--count", str(count), "--seed", str(seed),
                        "-o", str(path)], check=True, capture_output=True, text=True)
    return path


def bench(build_dir: pathlib.Path, dee: pathlib.Path, args) -> dict:
    command = [str(build_dir / "bin" / "de-render"), "--bench", str(dee), "--joints", "miter", "--leaf-tubelets",
               args.leaf_tubelets, "--warmup", str(args.warmup), "--frames", str(args.frames), "--repeats", str(args.repeats),
               "--size", args.size, "--plain", "--json"]
    t0 = time.monotonic()
    done = subprocess.run(command, check=True, capture_output=True, text=True)
    report = json.loads(done.stdout)
    report["wall_seconds"] = time.monotonic() - t0
    return report


def rows(report: dict) -> list[dict]:
    """One row per geometry: the tubelet variants (or the single tubelet scene), then the curves."""
    variants = report.get("variants") or {f"miter/leaf{report['leaf_tubelets']}": report["tubelets"]}
    curves = report["round_curves"]
    out = []
    for name, v in list(variants.items()) + [("round curves", curves)]:
        row = {
            "geometry": name,
            "primitives": v["primitives"],
            "leaves": v.get("leaves", v["primitives"]),
            "build_s": v["build_ms"] / 1000,
            "bytes_per_primitive": v["bytes_per_primitive"],
            "ms_per_frame": v["ms_per_frame_median"],
            "ratio_to_curves": v["ms_per_frame_median"] / curves["ms_per_frame_median"],
            "plain_ms_per_frame": v["plain_ms_per_frame_median"],
            "plain_ratio_to_curves": v["plain_ms_per_frame_median"] / curves["plain_ms_per_frame_median"],
        }
        if "callbacks_per_ray" in v:
            row["callbacks_per_ray"] = v["callbacks_per_ray"]
            row["kernel_calls_per_ray"] = v["kernel_calls_per_ray"]
        out.append(row)
    return out


def table(report: dict) -> str:
    lines = [f"{report['elements']} elements, {report['size'][0]}x{report['size'][1]}, {report['cores']} cores ({report['cpu']}); "
             f"{report['warmup']} warm-up frames, {report['frames']}-frame orbit x {report['repeats']}; "
             f"peak memory {report['peak_rss_bytes'] / 2 ** 30:.1f} GiB",
             "| geometry | primitives | leaves | build, s | B/primitive | ms/frame, shadows + AO (× curves) | "
             "ms/frame, neither (× curves) | callbacks per primary / shadow / AO ray |",
             "|---|---|---|---|---|---|---|---|"]
    for r in report["rows"]:
        calls = " / ".join(f"{r['callbacks_per_ray'][k]:.1f}" for k in ("primary", "shadow", "ao")) if "callbacks_per_ray" in r else "–"
        lines.append(f"| {r['geometry']} | {r['primitives']:,} | {r['leaves']:,} | {r['build_s']:.1f} | {r['bytes_per_primitive']:.0f} | "
                     f"{r['ms_per_frame']:.1f} ({r['ratio_to_curves']:.2f}×) | {r['plain_ms_per_frame']:.1f} "
                     f"({r['plain_ratio_to_curves']:.2f}×) | {calls} |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=1_000_000, help="elements (1 to 10⁶, de-scene's range)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--leaf-tubelets", default="1,8", help="tubelet leaf sizes side by side")
    parser.add_argument("--warmup", type=int, default=2)
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--size", default="1024x768")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    args = parser.parse_args()
    build_dir = pathlib.Path(os.environ.get("BUILD_DIR", REPO / "build")).resolve()
    dee = population_file(build_dir, args.count, args.seed)
    report = bench(build_dir, dee, args)
    report["cpu"] = CPU
    report["file_bytes"] = dee.stat().st_size
    report["rows"] = rows(report)
    out = build_dir / "bench" / f"population-{args.count}.json"
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(report, indent=2) + "\n")
    tmp.replace(out)
    print(json.dumps(report, indent=2) if args.json else table(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
