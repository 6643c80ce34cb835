#!/usr/bin/env python3
"""Approximation error against run time: extracts the DEs of the demo Gaussian random
field (128³, default spectrum) once, approximates them at δ_e ∈ {1, 2, 5, 10, 20}, measures every
approximation (de-approx --metrics), times rendering with de-render --bench on the whole
population and on its three largest elements, and writes BUILD_DIR/report/report.md (a table
shaped like the paper's Table 1 plus the metrics) and report.png (error against approximation
and render time, one point per δ_e). Reports, never fails on time.

    tests/bench/approx_report.py [--n 128] [--seed 7] [--full] [--json]    (BUILD_DIR=build)
                                 [--field PATH] [--label NAME] [--deltas 1,2,5,10,20] [--crossing LEVEL]
                                 [--reuse-extraction]

Both section modes are measured: the paper's radii (--sections paper: the table's first rows,
the rendering and the JSON keys of each δ_e as before) and calibrated sections (de-approx's
default share; under "calibrated" in each δ_e's JSON).

--field takes an existing scalar-field file (e.g. a DNS field from de-synth dns) instead of
synthesizing the GRF; --label names the data set in the report and its files (report-LABEL.md,
.json, .png; without it the names are the GRF's, as before).

--reuse-extraction keeps LABEL-des.h5 and LABEL-extraction.json from an earlier run (a 384³
extraction takes a quarter of an hour); the approximation and rendering are measured anew.

--render-only re-times the rendering rows of an existing report (after a renderer change) and
keeps its extraction and approximation.

--full renders with the paper's protocol (100 warm-up frames, 100-frame orbit x 10); the default
is a shorter one (5 warm-up, 30 frames x 3) so the report takes minutes, not an hour.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
DELTAS = [1, 2, 5, 10, 20]


def run(cmd):
    res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed:\n{res.stderr}")
    return res.stdout


def deltas_list(text):
    return [float(d) if "." in d else int(d) for d in text.split(",")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--field", type=pathlib.Path, help="an existing scalar-field file instead of the synthesized GRF")
    ap.add_argument("--label", help="the data set's name in the report and its file names")
    ap.add_argument("--deltas", type=deltas_list, default=DELTAS, help="comma separated δ_e")
    ap.add_argument("--crossing", type=float,
                    help="keep only the DEs whose scalar range holds this level (de-extract --crossing), as the paper "
                         "kept the DEs an isosurface crosses")
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--reuse-extraction", action="store_true",
                    help="keep the trajectory file and its extraction figures from an earlier run of the same data set")
    ap.add_argument("--render-only", action="store_true",
                    help="re-time only the rendering rows of an existing report (same --label), keeping its approximation")
    args = ap.parse_args()
    build = pathlib.Path(os.environ.get("BUILD_DIR", REPO / "build"))
    out = build / "report"
    out.mkdir(parents=True, exist_ok=True)
    tool = lambda name: build / "bin" / name
    protocol = [] if args.full else ["--warmup", 5, "--frames", 30, "--repeats", 3]
    # Without --label the files keep the names they always had.
    stem = args.label or (args.field.stem if args.field else f"grf{args.n}")
    dee_stem = args.label or (args.field.stem if args.field else "grf")
    report_name = f"report-{args.label}" if args.label else "report"

    if args.render_only:
        path = out / f"{report_name}.json"
        if not path.exists():
            sys.exit(f"--render-only: {path} is missing; run the report first")
        report = json.loads(path.read_text())
        for r in report["deltas"]:
            r["render_population"] = json.loads(run([tool("de-render"), "--bench", r["file"], "--json", *protocol]))
            r["render_few"] = json.loads(run([tool("de-render"), "--bench", r["file"], "--elements",
                                              ",".join(map(str, report["largest_elements"])), "--json", *protocol]))
        report["full_protocol"] = args.full
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(report, indent=2))
        tmp.replace(path)
        write_markdown(out / f"{report_name}.md", report, png=f"{report_name}.png")
        plot(out / f"{report_name}.png", report)
        print(json.dumps(report, indent=2) if args.json else (out / f"{report_name}.md").read_text())
        return

    if args.field:
        field = args.field.resolve()
        if not field.exists():
            sys.exit(f"--field {field}: no such file")
    else:
        field = out / f"grf{args.n}.h5"
        run([tool("de-synth"), "grf", "--n", args.n, "--seed", args.seed, "-o", field])
    des = out / f"{stem}-des.h5"
    extraction_json = out / f"{stem}-extraction.json"
    if args.reuse_extraction and des.exists() and extraction_json.exists() and \
            json.loads(extraction_json.read_text()).get("crossing") == args.crossing:
        extraction = json.loads(extraction_json.read_text())
    else:
        t0 = time.monotonic()
        crossing = ["--crossing", f"{args.crossing:.17g}"] if args.crossing is not None else []
        extraction = json.loads(run([tool("de-extract"), field, "-o", des, "--json", *crossing]))
        extraction["crossing"] = args.crossing
        extraction["wall_seconds"] = time.monotonic() - t0
        extraction_json.write_text(json.dumps(extraction, indent=2))
    deltas = ",".join(map(str, args.deltas))
    approx = json.loads(run([tool("de-approx"), des, "--delta", deltas, "-o", out / f"{dee_stem}-d{{delta}}.dee",
                             "--sections", "paper", "--metrics", "--json"]))
    calibrated = json.loads(run([tool("de-approx"), des, "--delta", deltas,
                                 "-o", out / f"{dee_stem}-calibrated-d{{delta}}.dee",
                                 "--sections", "calibrated", "--metrics", "--json"]))
    rows = []
    for o, c in zip(approx["outputs"], calibrated["outputs"]):
        dee = o["file"]
        population = json.loads(run([tool("de-render"), "--bench", dee, "--json", *protocol]))
        rows.append({**o, "render_population": population,
                     "calibrated": {**c, "section_coverage": calibrated.get("section_coverage")}})
    # The three largest elements (most grid points), rendered together.
    largest = largest_elements(des, 3)
    for r in rows:
        few = json.loads(run([tool("de-render"), "--bench", r["file"], "--elements", ",".join(map(str, largest)),
                              "--json", *protocol]))
        r["render_few"] = few
    n = extraction["dims"][0] if args.field else args.n
    report = {"n": n, "seed": None if args.field else args.seed, "full_protocol": args.full, "extraction": extraction,
              "approximation": {k: v for k, v in approx.items() if k != "outputs"}, "largest_elements": largest,
              "deltas": rows, "label": args.label, "field": str(field),
              "calibrated_approximation": {k: v for k, v in calibrated.items() if k != "outputs"}}
    (out / f"{report_name}.json").write_text(json.dumps(report, indent=2))
    write_markdown(out / f"{report_name}.md", report, png=f"{report_name}.png")
    plot(out / f"{report_name}.png", report)
    print(json.dumps(report, indent=2) if args.json else (out / f"{report_name}.md").read_text())


def largest_elements(des, count):
    """Ids of the elements with the most grid points (the trajectory file's elements/ table)."""
    import h5py
    with h5py.File(des, "r") as f:
        ids, points = f["elements/id"][:], f["elements/grid_points"][:]
    return [int(i) for _, i in sorted(zip(points.tolist(), ids.tolist()), reverse=True)[:count]]


def title(r):
    if r.get("label"):
        return f"{r['label']} ({'x'.join(map(str, r['extraction']['dims']))})"
    if r.get("seed") is None:
        return f"{pathlib.Path(r['field']).name} ({'x'.join(map(str, r['extraction']['dims']))})"
    return f"GRF {r['n']}³, seed {r['seed']}"


def write_markdown(path, r, png="report.png"):
    e = r["extraction"]
    full_mb = r["deltas"][0]["bytes_full_geometry"] / 1e6
    lines = [
        f"# Approximation report: {title(r)}",
        "",
        f"Extraction: {e['elements']} DEs from {e['maxima']} maxima and {e['minima']} minima, "
        f"{e['seconds_extract']:.1f} s (+ {e['seconds_store']:.1f} s storing), Taylor scale {e['taylor_scale_cells']:.2f} cells, "
        f"linear length {e['linear_length_mean_taylor']:.2f} ± {e['linear_length_std_taylor']:.2f} Taylor scales.",
        f"Rendering: de-render --bench, {'the paper protocol' if r['full_protocol'] else 'short protocol (5 warm-up, 30-frame orbit x 3)'}, "
        "1024x768, shadows, 1 AO sample; medians.",
        "",
        "| | " + " | ".join(f"δ_e = {d['delta_e']:g}" for d in r["deltas"]) + " |",
        "|---|" + "---|" * len(r["deltas"]),
        f"| full geometry: points / trajectories / MB | {e['stored_points']:,} / {e['stored_trajectories']:,} / {full_mb:.0f} |"
        + " |" * (len(r["deltas"]) - 1),
    ]

    def row(name, fn):
        lines.append(f"| {name} | " + " | ".join(fn(d) for d in r["deltas"]) + " |")

    row("#ellipses", lambda d: f"{d['ellipses']:,}")
    row("avg. line length (ellipses per DE)", lambda d: f"{d['ellipses'] / e['elements']:.2f}")
    row("size [MB]", lambda d: f"{d['bytes'] / 1e6:.3f}")
    row("ratio to full", lambda d: f"{d['ratio_to_full']:.0f}x")
    row("dense centre-line error max / mean [cells] (the paper's rule bounds midpoints only)",
        lambda d: f"{d['centre_error_max_cells']:.2f} / {d['centre_error_mean_cells']:.2f}")
    row("coverage of trajectory points", lambda d: f"{100 * d['coverage']:.1f}%")
    row("distance to surface p50 / p95 [cells]", lambda d: f"{d['surface_distance_p50_cells']:.2f} / {d['surface_distance_p95_cells']:.2f}")
    row("radius scale k for 50% coverage", lambda d: f"{d['radius_scale_for_coverage'].get('0.50', float('nan')):.2f}")
    q = r["calibrated_approximation"].get("section_coverage")
    calibrated = f"calibrated sections (q = {q:g})" if q is not None else "calibrated sections"
    row(f"coverage of trajectory points, {calibrated}", lambda d: f"{100 * d['calibrated']['coverage']:.1f}%")
    row(f"distance to surface p50 / p95 [cells], {calibrated}",
        lambda d: f"{d['calibrated']['surface_distance_p50_cells']:.2f} / {d['calibrated']['surface_distance_p95_cells']:.2f}")
    row("approximation time [s, CPU]", lambda d: f"{d['approximation_seconds_cpu']:.2f}")
    row("render, population [ms/frame]", lambda d: f"{d['render_population']['tubelets']['ms_per_frame_median']:.1f}")
    row("render, 3 largest DEs [ms/frame]", lambda d: f"{d['render_few']['tubelets']['ms_per_frame_median']:.1f}")
    row("tubelets / Embree round curves, population", lambda d: f"{d['render_population']['ratio_tubelets_to_curves']:.2f}")
    lines += ["", "Coverage, distance and rendering rows above the calibrated ones are for the paper's radii (r = √λ).",
              "", f"![error against run time]({png})", ""]
    path.write_text("\n".join(lines))


def plot(path, r):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    err = [d["centre_error_mean_cells"] for d in r["deltas"]]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(err, [d["approximation_seconds_cpu"] for d in r["deltas"]], "o-", label="approximation time [s, CPU]")
    ax.set_xlabel("mean centre-line error [cells]")
    ax.set_ylabel("approximation time [s]")
    ax2 = ax.twinx()
    ax2.plot(err, [d["render_population"]["tubelets"]["ms_per_frame_median"] for d in r["deltas"]], "s--", color="C1",
             label="render time, population [ms/frame]")
    ax2.set_ylabel("render time [ms/frame]")
    for d, x in zip(r["deltas"], err):
        ax.annotate(f"δ_e={d['delta_e']:g}", (x, d["approximation_seconds_cpu"]), textcoords="offset points", xytext=(4, 4), fontsize=8)
    fig.legend(loc="upper center", fontsize=8)
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=120)
    tmp.replace(path)


if __name__ == "__main__":
    sys.exit(main())
