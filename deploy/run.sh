#!/usr/bin/env bash
# Flotilla set-up and entry points, for a fresh Debian 12 machine (run as root to install).
#   deploy/run.sh setup   install the Debian packages the project needs (idempotent)
#   deploy/run.sh build   configure and build (Release, ccache when present) into build/
#   deploy/run.sh test    setup + build + the whole test suite (ctest)
#   deploy/run.sh train   setup + build + train paper_2usv on this box, then evaluate it
# Environment: BUILD_DIR (default <repo>/build), JOBS (default: number of cores),
#   CTEST_ARGS (extra ctest arguments, e.g. "-LE long" to skip long tests),
#   TRAIN_MINUTES (default 5), RUN_DIR (default runs/paper_2usv-<time>).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
JOBS="${JOBS:-$(nproc)}"

# Exactly what the project builds and runs with, all from Debian 12.
PACKAGES=(
  build-essential cmake pkg-config ccache git
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev
  libtorch-dev libopenblas0-pthread
  libprotobuf-dev protobuf-compiler
  libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcairo2-dev
  nlohmann-json3-dev libspdlog-dev
  gnuplot-nox
)

log() { echo "[run.sh] $*" >&2; }

setup() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ "${#missing[@]}" -eq 0 ]; then
    log "all ${#PACKAGES[@]} packages present"
    return 0
  fi
  if [ "$(id -u)" -ne 0 ]; then
    log "missing packages: ${missing[*]}; run as root (or: sudo apt-get install ${missing[*]})"
    exit 1
  fi
  log "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS"
  log "binaries in $BUILD_DIR/bin"
}

run_tests() {
  # Each test uses its own DDS domain and temp files, so tests run in parallel.
  # shellcheck disable=SC2086
  (cd "$BUILD_DIR" && ctest --output-on-failure -j "$JOBS" ${CTEST_ARGS:-})
}

train() {
  local minutes="${TRAIN_MINUTES:-5}"
  local run_dir="${RUN_DIR:-$ROOT/runs/paper_2usv-$(date +%Y%m%d-%H%M%S)}"
  "$BUILD_DIR/bin/flotilla" train --config "$ROOT/deploy/configs/experiment_paper_2usv.textproto" \
    --actors 2 --minutes "$minutes" --run-dir "$run_dir"
  log "evaluating the learned policy and the APF baseline on the same 500 episodes"
  "$BUILD_DIR/bin/flotilla" eval --policy "$run_dir/policy.pb" \
    --config "$ROOT/deploy/configs/paper_2usv.textproto" --episodes 500 --seed 1
  "$BUILD_DIR/bin/flotilla" eval --controller apf \
    --config "$ROOT/deploy/configs/paper_2usv.textproto" --episodes 500 --seed 1
}

case "${1:-}" in
  setup) setup ;;
  build) build ;;
  test) setup; build; run_tests ;;
  train) setup; build; train ;;
  *)
    sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    [ -n "${1:-}" ] && { log "unknown verb '$1'"; exit 2; }
    exit 2
    ;;
esac
