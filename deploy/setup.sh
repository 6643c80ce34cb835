#!/usr/bin/env bash
# Installs every dependency of the project: Debian packages by apt-get, Python packages into a
# virtual environment under the build folder. Idempotent: a second run installs nothing new.
#
# Usage: deploy/setup.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-${BUILD_DIR:-build}}

# One package list; each later capability adds its own line here.
debian_packages=(
  build-essential cmake ninja-build pkg-config git   # the build
  zlib1g-dev                                         # CRC-32 of the .dee file
  nlohmann-json3-dev                                 # JSON (protocol, benchmark reports)
  libembree-dev libtbb-dev                           # ray tracing kernels, parallel tiles
  libturbojpeg0-dev libopenimageio-dev               # JPEG frames; PNG, EXR, TIFF images
  libcli11-dev                                       # command-line parsing
  libhdf5-dev libfftw3-dev                           # scalar fields and trajectory files; synthetic turbulence
  libcpp-httplib-dev                                 # the server's REST API, static files, MJPEG
  libboost-dev                                       # Boost.Beast: the server's WebSocket endpoint
  libarchive-dev                                     # batch-job frame archives (tar)
  prometheus-cpp-dev                                 # the server's metrics: registry, counters, histogram, text format
  libgtest-dev googletest                            # unit tests (ctest)
  clang libclang-rt-14-dev                           # fuzz targets (libFuzzer, tests/fuzz)
  chromium                                           # browser tests (Playwright drives it)
  python3 python3-venv                               # API / tool tests (pytest)
  systemd                                            # systemd-analyze verify of deploy/systemd/ (tests)
  nginx-light openssl                                # the page behind a TLS proxy under a path prefix (tests)
  slurm-wlm munge                                    # a single-node Slurm for deploy/slurm/ (tests)
  ruby                                               # erb: the Open OnDemand app's templates (tests)
)

missing=()
for p in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -q
  $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Python packages: pinned in deploy/requirements.txt, installed into BUILD_DIR/venv.
venv="$build_dir/venv"
if [ ! -x "$venv/bin/python" ]; then
  echo "setup: creating Python venv in $venv"
  mkdir -p "$build_dir"
  python3 -m venv "$venv"
fi
stamp="$venv/.requirements-installed"
if [ ! -f "$stamp" ] || ! cmp -s deploy/requirements.txt "$stamp"; then
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r deploy/requirements.txt
  cp deploy/requirements.txt "$stamp"
fi
echo "setup: dependencies present (venv: $venv)"
