#!/usr/bin/env python3
"""Distributed DE extraction benchmark (ARCHITECTURE.md, "Distributed extraction"): one field
extracted by de-extract as P = 1, 2, 4 ranks of one thread each under mpirun (4 oversubscribed on a 2-core machine), and
as one process of two threads. Per run: wall time, RK4 steps, hand-offs per owned point, bytes
each rank sent, and each rank's peak resident memory against the grid points it holds (its own
and the ghosts), step by step (read, trace, label, store). Then strong scaling (1 rank of 1 thread against 2 ranks of 1 thread), the
2 × 1 against 1 × 2 ratio, and the extrapolation (--model) to 2048³ on 64 nodes and the paper's
jet flame 2 on 16 nodes. Checks that every run wrote the same file contents. Reports, never
fails on time.

    tests/bench/distributed_extract_bench.py [--n 256] [--seed 7] [--runs 1x1,2x1,4x1,1x2] [--json]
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
sys.path.insert(0, str(REPO / "tests" / "tools"))
from h5_contents import differences  # noqa: E402
from mpi_run import mpi_env, mpirun_command  # noqa: E402

CPU = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), "?")


def run_once(extract, field, out, ranks, threads):
    args = [field, "-o", out, "--json", "--threads", threads]
    command = mpirun_command(ranks, extract, *args) if ranks > 1 else [str(extract), *map(str, args)]
    t0 = time.monotonic()
    done = subprocess.run(command, check=True, capture_output=True, text=True, env=mpi_env())
    summary = json.loads(done.stdout)
    summary["wall_seconds"] = time.monotonic() - t0
    return summary


# Bytes a rank holds (ARCHITECTURE.md, "Distributed extraction", where the bytes go), in the
# two steps that peak. Tracing: per owned point one direction's ends (12), the other's image
# indices (2) and the known cells (1.5); per gradient point (3 ghost planes) 12. Storing: per
# owned point the labels (4); per φ point (5 ghost planes) 8 and per gradient point 12. Walkers,
# batches of stored trajectories, the registry's bins and the process itself a fixed amount.
TRACE_OWNED_BYTES, STORE_OWNED_BYTES, PHI_BYTES, GRADIENT_BYTES = 15.5, 4, 8, 12
FIXED_BYTES = 9 * 2 ** 20 + 25 * 2 ** 20 + 8 * 2 ** 20 + 28 * 2 ** 20


def model(per_point_seconds, handoffs_per_point, bytes_per_point, measured_planes, thread_efficiency,
          store_trace_seconds_per_point, write_seconds_per_point):
    """Time, traffic and memory per rank for two large cases, from this machine's per-core rate.
    Assumes: 28-core nodes, as one rank per core or one rank of 28 threads per node (each thread
    at `thread_efficiency` of a lone one, as measured here with 2); the per-core rate measured
    here; hand-offs and bytes sent per point as measured at P = 4 on slabs of `measured_planes`,
    growing with the slab surface (x measured_planes / planes per rank); exchange latency left out. Storing is
    the stored trajectories traced in full, which shares out over the ranks like the tracing
    (its rate measured with one rank of one thread), and rank 0 writing every one of them, which
    does not: its time per point as measured here (a local disk), times the points."""
    cases = [("2048^3 on 64 nodes", (2048, 2048, 2048), 64), ("jet flame 2 (2880 x 1920 x 512) on 16 nodes", (2880, 1920, 512), 16)]
    cores = 28
    out = []
    layouts = (("rank per core", cores), ("rank per node", 1))
    for (name, (nx, ny, nz), nodes), (layout, per_node) in [(case, how) for case in cases for how in layouts]:
        ranks = nodes * per_node
        threads = cores // per_node
        points, plane = nx * ny * nz, nx * ny
        planes = nz / ranks
        per_rank = points / ranks
        # Slab surfaces: hand-offs scale with 1/thickness against the slabs measured.
        surface = measured_planes / max(planes, 1e-9)
        gradient = (planes + 3) * plane * GRADIENT_BYTES
        memory = FIXED_BYTES + max(per_rank * TRACE_OWNED_BYTES + gradient,
                                   per_rank * STORE_OWNED_BYTES + (planes + 5) * plane * PHI_BYTES + gradient)
        out.append({"case": f"{name}, {layout}", "ranks": ranks, "threads": threads, "points_per_rank": per_rank,
                    "planes_per_rank_as_slabs": planes, "slabs_possible": planes >= 2,
                    "seconds_compute": per_rank * per_point_seconds / (1 if threads == 1 else threads * thread_efficiency),
                    "seconds_store_tracing": per_rank * store_trace_seconds_per_point
                    / (1 if threads == 1 else threads * thread_efficiency),
                    "seconds_store_writing_by_rank_0": points * write_seconds_per_point,
                    "handoffs_per_rank": per_rank * handoffs_per_point * surface,
                    "bytes_sent_per_rank": per_rank * bytes_per_point * surface,
                    "memory_per_rank_gib": memory / 2 ** 30, "memory_per_node_gib": per_node * memory / 2 ** 30})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--runs", default="1x1,2x1,4x1,1x2", help="RANKSxTHREADS, comma separated")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    build = pathlib.Path(os.environ.get("BUILD_DIR", REPO / "build"))
    out_dir = build / "bench"
    out_dir.mkdir(parents=True, exist_ok=True)
    field = out_dir / f"grf{args.n}-s{args.seed}.h5"
    if not field.exists():
        subprocess.run([str(build / "bin" / "de-synth"), "grf", "--n", str(args.n), "--seed", str(args.seed), "-o", str(field)],
                       check=True, capture_output=True)
    runs, first_file = [], None
    for spec in args.runs.split(","):
        ranks, threads = map(int, spec.split("x"))
        out = out_dir / f"grf{args.n}-des-{ranks}x{threads}.h5"
        s = run_once(build / "bin" / "de-extract", field, out, ranks, threads)
        owned = sum(r["owned_points"] for r in s["per_rank"])
        runs.append({"ranks": ranks, "threads": threads, "wall_seconds": s["wall_seconds"],
                     "seconds_extract": s["seconds_extract"], "seconds_store": s["seconds_store"],
                     "seconds_store_writing": s["seconds_store_writing"],
                     "trajectory_steps": s["trajectory_steps"], "handoffs_per_owned_point": s["handoffs"] / owned,
                     "exchange_rounds": s["exchange_rounds"],
                     "bytes_sent_per_rank": [r["bytes_sent_tracing"] for r in s["per_rank"]],
                     "peak_rss_bytes_per_rank": [r["peak_rss_bytes"] for r in s["per_rank"]],
                     "bytes_per_owned_point": [r["peak_rss_bytes"] / r["owned_points"] for r in s["per_rank"]],
                     "bytes_per_held_point": [r["peak_rss_bytes"] / r["field_points_held"] for r in s["per_rank"]],
                     "bytes_per_held_point_by_step": [{k: v / r["field_points_held"] for k, v in r["peak_rss_bytes_by_step"].items()}
                                                      for r in s["per_rank"]],
                     "same_file_as_first": first_file is None or differences(first_file, out) == [],
                     "elements": s["elements"]})
        first_file = first_file or out
    by = {(r["ranks"], r["threads"]): r for r in runs}
    report = {"cpu": CPU, "cores": os.cpu_count(), "n": args.n, "seed": args.seed, "runs": runs}
    if (1, 1) in by and (2, 1) in by:
        report["strong_scaling_2_ranks"] = by[(1, 1)]["seconds_extract"] / by[(2, 1)]["seconds_extract"]
    if (1, 2) in by and (2, 1) in by:
        report["two_ranks_against_two_threads"] = by[(1, 2)]["seconds_extract"] / by[(2, 1)]["seconds_extract"]
    if (1, 1) in by and (4, 1) in by:
        report["steps_4_ranks_over_1"] = by[(4, 1)]["trajectory_steps"] / by[(1, 1)]["trajectory_steps"]
    if (1, 1) in by:
        one = by[(1, 1)]
        many = by.get((4, 1), one)
        two_threads = by.get((1, 2))
        efficiency = one["seconds_extract"] / (2 * two_threads["seconds_extract"]) if two_threads else 0.85
        report["model"] = model(one["seconds_extract"] / args.n ** 3, many["handoffs_per_owned_point"],
                                sum(many["bytes_sent_per_rank"]) / args.n ** 3, args.n / many["ranks"], efficiency,
                                (one["seconds_store"] - one["seconds_store_writing"]) / args.n ** 3,
                                one["seconds_store_writing"] / args.n ** 3)
    (out_dir / "distributed_extract.json").write_text(json.dumps(report, indent=2))
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print(f"Distributed extraction, GRF {args.n}^3 seed {args.seed}, {CPU}, {os.cpu_count()} cores")
    print(f"{'ranks x threads':>15} {'extract s':>9} {'store s':>8} {'wall s':>7} {'steps':>11} {'handoffs/pt':>11} "
          f"{'MB sent/rank':>12} {'B/held pt':>9} {'same':>5}  B/held pt by step (the rank that peaks)")
    for r in runs:
        print(f"{r['ranks']:>11} x {r['threads']} {r['seconds_extract']:9.1f} {r['seconds_store']:8.1f} {r['wall_seconds']:7.1f} "
              f"{r['trajectory_steps']:11d} {r['handoffs_per_owned_point']:11.3f} "
              f"{max(r['bytes_sent_per_rank']) / 1e6:12.1f} {max(r['bytes_per_held_point']):9.1f} {str(r['same_file_as_first']):>5}  "
              + " ".join(f"{k} {v:.1f}" for k, v in max(r["bytes_per_held_point_by_step"], key=lambda x: max(x.values())).items()))
    for key in ("strong_scaling_2_ranks", "two_ranks_against_two_threads", "steps_4_ranks_over_1"):
        if key in report:
            print(f"{key}: {report[key]:.3f}")
    for m in report.get("model", []):
        print(f"model {m['case']}: {m['ranks']} ranks, {m['points_per_rank']:.3g} points and {m['planes_per_rank_as_slabs']:.2f} "
              f"planes each, {m['seconds_compute']:.0f} s of tracing, {m['seconds_store_tracing']:.0f} s of tracing stored "
              f"trajectories and {m['seconds_store_writing_by_rank_0'] / 3600:.1f} h of rank 0 writing them, "
              f"{m['bytes_sent_per_rank'] / 1e6:.0f} MB sent per rank, "
              f"{m['memory_per_rank_gib']:.2f} GiB per rank, {m['memory_per_node_gib']:.1f} per node")


if __name__ == "__main__":
    main()
