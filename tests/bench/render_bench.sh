#!/usr/bin/env bash
# The rendering benchmark: de-render --bench with the paper's protocol (camera fitted
# to the bounds, 1024x768, shadows, 1 AO sample, no accumulation, 100 warm-up frames, then a
# 100-frame 360° orbit repeated 10 times) on the helix and the population demo scenes. Tubelets
# and Embree's native round curves run side by side in one process. Writes one JSON report per
# scene to BUILD_DIR/bench/ and prints the medians and ratios. Reports, never fails on time.
#
# Usage: tests/bench/render_bench.sh [--warmup N --frames N --repeats N]   (BUILD_DIR=build)
set -euo pipefail
cd "$(dirname "$0")/../.."
build_dir=${BUILD_DIR:-build}
out="$build_dir/bench"
mkdir -p "$out"
cmake --build "$build_dir" --target de-render > /dev/null
for scene in helix population; do
  "$build_dir/bin/de-render" --bench --demo "$scene" --json "$@" > "$out/render-$scene.json.tmp"
  mv "$out/render-$scene.json.tmp" "$out/render-$scene.json"
  python3 - "$out/render-$scene.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
t, c = r["tubelets"], r["round_curves"]
print(f"{r['scene']:>10}: tubelets {t['ms_per_frame_median']:.2f} ms/frame ({t['core_ms_per_frame']:.1f} core-ms, "
      f"{t['primitives']} prims), round curves {c['ms_per_frame_median']:.2f} ms/frame ({c['core_ms_per_frame']:.1f} core-ms), "
      f"ratio {r['ratio_tubelets_to_curves']:.2f}, {r['cores']} cores, rays/frame {t['rays_per_frame']}")
PY
done
