#!/usr/bin/env bash
# Runs every test: installs what is missing, builds, runs ctest (unit tests), then pytest
# (the command-line tools, the REST/WebSocket API against a started de-server, and the web
# client in Debian's chromium through Playwright).
#
# Usage: deploy/test.sh            (BUILD_DIR=build by default)
# Set DE_SANITIZE=0 to skip the address/undefined-sanitizer passes, DE_FUZZ_SECONDS=0 to skip the
# bounded fuzzing runs (default 60 s per target; tests/fuzz/run.sh runs them longer).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}

deploy/setup.sh "$build_dir"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build_dir"

ctest --test-dir "$build_dir" --output-on-failure -j 2

# The file readers and request parsers must survive any byte sequence: run their tests (and the
# geometry kernels') under ASan and UBSan.
if [ "${DE_SANITIZE:-1}" != 0 ]; then
  san_dir="$build_dir/sanitize"
  cmake -S . -B "$san_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDE_SANITIZE=ON > /dev/null
  cmake --build "$san_dir" --target de_unit_tests de-server de-scene
  "$san_dir/bin/de_unit_tests" --gtest_filter='DeeFile.*:DeeWriter.*:Tubelet.*:TubeletIntersect.*:Joints.*:FarOrigin.*:Cubic*:FieldIo.*:SpectralBox.*:DnsSolver.*:DnsRun.*:DnsField.*:TrajectoryFile.*:RenderRequest.*:JobRequest.*:ClientMessage.*:RequestParsing.*:AccessPolicy.*:RenderScheduler.*:SceneCache.*:DatasetCatalog.*:ElementQuery.*:ElementQueryParameters.*:UrlValues.*:ErrorAnswer.*:Responses.*:Session.*:SessionManager.*:JobManager.*:JobState.*:Metrics.*:AtomicFile.*:Eigen2.*:ImageFormat.*:MovingQuality.*:FrameDepth.*:Framebuffer.*:AcceptEncoding.*:VtkPolyData.*:SpatialRegion.*:ElementStats.*:ElementColors.*:Pick.*' \
    --gtest_brief=1
fi

# The parsers of outside bytes under libFuzzer (clang, ASan, UBSan), each for a bounded time on
# its seed corpus: a crash, a sanitizer report or an exception of the wrong type fails the run.
if [ "${DE_FUZZ_SECONDS:-60}" != 0 ]; then
  BUILD_DIR="$build_dir" tests/fuzz/run.sh "${DE_FUZZ_SECONDS:-60}"
fi

DE_BUILD_DIR="$(cd "$build_dir" && pwd)" "$build_dir/venv/bin/python" -m pytest -q tests/tools tests/api tests/e2e

# The server again, built with the sanitizers: the API tests drive its sockets, sessions and
# jobs from many threads, where a race or a use after free would show.
if [ "${DE_SANITIZE:-1}" != 0 ]; then
  DE_BUILD_DIR="$(cd "$san_dir" && pwd)" "$build_dir/venv/bin/python" -m pytest -q tests/api
fi
