#!/usr/bin/env bash
# The rendering benchmark: de-render --bench with the paper's protocol (camera fitted
# to the bounds, 1024x768, shadows, 1 AO sample, no accumulation, 100 warm-up frames, then a
# 100-frame 360° orbit repeated 10 times) on the helix and the population demo scenes, and on the
# demo fields' approximations (GRF and DNS) when deploy/run.sh has made them, the 128³ DNS
# population when dns_data.py has made it, and a population of 20,000 elements. Tubelets in each
# joint mode (gap, miter, round) and Embree's native round curves run side by side in one process. Writes one
# JSON report per scene to BUILD_DIR/bench/ and prints the medians and ratios. Reports, never
# fails on time.
#
# Each report also gives the scene's build time (tubelets + BVH) and bytes (Embree's memory
# monitor plus the tubelets), and the kernel calls per primary hit (all rays), counted
# in an extra orbit outside the timed ones, and the share of them that the float test (step 0)
# could not decide and left to the double kernel (the float path's fall-back share).
#
# Each report also gives, per primary, shadow and AO ray, the leaf callbacks Embree makes and the
# kernel calls they make; `--leaf-tubelets 1,4,8` sets leaves of several tubelets side by side.
#
# Usage: tests/bench/render_bench.sh [--warmup N --frames N --repeats N] [--build-quality low|medium|high]
#                                    [--leaf-tubelets N,N,...]
#                                    (BUILD_DIR=build)
set -euo pipefail
cd "$(dirname "$0")/../.."
build_dir=${BUILD_DIR:-build}
out="$build_dir/bench"
mkdir -p "$out"
cmake --build "$build_dir" --target de-render > /dev/null
scenes=(helix population)
for demo in grf64-d5 dns64x3-d5; do
  [ -f "$build_dir/demo/$demo.dee" ] && scenes+=("$build_dir/demo/$demo.dee")
done
# The paper-scale population (every DE of the 128³ DNS), once made by
# `python3 tests/bench/dns_data.py --n 128 --population` (about 15 minutes on 2 cores).
population=$(BUILD_DIR="$build_dir" python3 tests/bench/dns_data.py --n 128 --population --cached-only)
[ -n "$population" ] && scenes+=("$population")
# A population of 20,000 DE-like elements (13 samples each on average: 260,000 ellipses), the
# paper-scale scene in the number of ellipses, which our DNS populations do not reach.
mkdir -p "$out"
[ -f "$out/population20000.dee" ] || "$build_dir/bin/de-scene" make population --count 20000 -o "$out/population20000.dee" > /dev/null
scenes+=("$out/population20000.dee")
for scene in "${scenes[@]}"; do
  if [ -f "$scene" ]; then source=("$scene"); name=$(basename "$scene" .dee); else source=(--demo "$scene"); name=$scene; fi
  "$build_dir/bin/de-render" --bench "${source[@]}" --joints all --json "$@" > "$out/render-$name.json.tmp"
  mv "$out/render-$name.json.tmp" "$out/render-$name.json"
  python3 - "$out/render-$name.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
c = r["round_curves"]
print(f"{r['scene']}: round curves {c['ms_per_frame_median']:.2f} ms/frame ({c['core_ms_per_frame']:.1f} core-ms, "
      f"{c['primitives']} prims, build {c['build_ms']:.1f} ms, {c['bytes_per_primitive']:.0f} B/prim), {r['cores']} cores, "
      f"BVH {r['build_quality']}")
for mode, t in r["variants"].items():
    print(f"  tubelets {mode:>5}: {t['ms_per_frame_median']:.2f} ms/frame ({t['core_ms_per_frame']:.1f} core-ms, "
          f"{t['primitives']} prims, build {t['build_ms']:.1f} ms, {t['bytes_per_primitive']:.0f} B/tubelet, "
          f"{t['kernel_calls_per_hit_pixel']:.2f} kernel calls per hit pixel, {100 * t['float_fallback_share']:.0f}% past the float test), ratio to {r['first_variant']} {t['ratio_to_first']:.2f}, "
          f"to curves {t['ratio_to_curves']:.2f}; per primary / shadow / AO ray: "
          + " / ".join(f"{t['callbacks_per_ray'][k]:.1f}" for k in ("primary", "shadow", "ao")) + " callbacks, "
          + " / ".join(f"{t['kernel_calls_per_ray'][k]:.1f}" for k in ("primary", "shadow", "ao")) + " kernel calls")
PY
done
