#!/usr/bin/env bash
# The main job. Until the server lands: installs what is missing, builds, writes the built-in
# scenes as .dee files (if not there yet), validates them, and renders each with the paper's
# lighting (shadows, ambient occlusion) to a PNG.
#
# Usage: deploy/run.sh   (BUILD_DIR=build by default; output under BUILD_DIR/demo)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}

deploy/setup.sh "$build_dir" > /dev/null
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build_dir" --target de-scene de-render > /dev/null

demo="$build_dir/demo"
mkdir -p "$demo"
for scene in straight helix torus population; do
  [ -f "$demo/$scene.dee" ] || "$build_dir/core/de-scene" make "$scene" -o "$demo/$scene.dee"
  "$build_dir/core/de-scene" inspect "$demo/$scene.dee"
  "$build_dir/core/de-render" "$demo/$scene.dee" -o "$demo/$scene.png" --shadows --ao 4 --accumulate 8
done
echo "demo data and images: $demo"
