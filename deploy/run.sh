#!/usr/bin/env bash
# Flotilla set-up and entry points, for a fresh Debian 12 machine (run as root to install).
#   deploy/run.sh setup   install the Debian packages the project needs (idempotent)
#   deploy/run.sh build   configure and build (Release, ccache when present) into build/
#   deploy/run.sh test    setup + build + the whole test suite (ctest)
#   deploy/run.sh train [SCENARIO]   setup + build + train SCENARIO (2usv, 3usv or 4usv;
#                         default 2usv) on this box, then evaluate it next to APF
#   deploy/run.sh job NAME   setup + build + `flotilla job deploy/jobs/NAME.textproto`: an
#                         experiment pipeline (training runs, evaluations beside APF, tables,
#                         figures, benchmarks) in JOB_DIR (default runs/NAME); the same
#                         command again resumes it. The jobs of deploy/jobs/:
#   deploy/run.sh paper   = job paper: the paper's Figures 3-7 and result tables (3 seeds)
#   deploy/run.sh fleet   = job fleet: one shared policy on 2-4 USVs, evaluated on K = 2..8
#   deploy/run.sh any-fleet   = job any_fleet: the set-based policy on K = 2..8 and held-out
#                         layouts (5 seeds)
#   deploy/run.sh bench   = job bench: every benchmark in one sitting, and the fleet-size costs
#   deploy/run.sh job figure3_4usv   Figure 3 on paper_4usv: pooled-critic MADDPG, MATD3,
#                         shared-actor DDPG and REINFORCE (5 seeds)
#   deploy/run.sh fuzz [SECONDS]   every libFuzzer target of tests/fuzz for SECONDS each
#                         (default 600), in FUZZ_DIR (default build-fuzz/); fails on a finding
#   deploy/run.sh test-asan   setup + the suite built with ASan + UBSan, in build-asan/
#   deploy/run.sh test-tsan   setup + the suite built with ThreadSanitizer, in build-tsan/
#   deploy/run.sh soak [MINUTES]   setup + build + the chaos soak (root): flotilla train of
#                         paper_2usv with 3 actors for MINUTES (default 15) while actors and the
#                         learner are SIGKILLed and an actor host's link is cut, then the books
#                         and the policy against the target, in SOAK_DIR
# Environment: BUILD_DIR (default <repo>/build), JOBS (default: number of cores),
#   CTEST_ARGS (extra ctest arguments, e.g. "-LE long" to skip long tests),
#   TRAIN_MINUTES (default 5 for 2usv, 15 for 3usv and 4usv), RUN_DIR (default
#   runs/paper_<K>usv-<time>); JOB_DIR (a job's output folder, default runs/<job name>),
#   JOB_ARGS (more `flotilla job` flags, e.g. "--seeds 1 2" or "--dry-run");
#   SOAK_DIR (default runs/soak-<time>), SOAK_SEED (the kill timetable's, default 1).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
JOBS="${JOBS:-$(nproc)}"

# Exactly what the project builds and runs with, all from Debian 12.
PACKAGES=(
  build-essential cmake pkg-config ccache git
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev
  libtorch-dev libopenblas0-pthread libblas-dev
  libxsmm-dev  # JIT kernels for the learner's narrow matrix products
  libgloo-dev  # the headers of c10d's Gloo process group (data-parallel learners)
  libprotobuf-dev protobuf-compiler
  libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libclang-rt-14-dev  # fuzzer/FuzzedDataProvider.h: every build compiles the fuzz targets
  libssl-dev openssl
  libcairo2-dev
  nlohmann-json3-dev libspdlog-dev
  gnuplot-nox
  iproute2 libyaml-cpp-dev prometheus prometheus-cpp-dev
  # The Python module (python/): bindings, its tests, and the PyTorch example.
  python3-dev pybind11-dev python3-numpy python3-pytest python3-torch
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
  local scenario="${1:-2usv}"
  case "$scenario" in
    2usv | 3usv | 4usv) ;;
    *) log "train: unknown scenario '$scenario' (choose 2usv, 3usv or 4usv)"; exit 2 ;;
  esac
  local default_minutes=15
  [ "$scenario" = 2usv ] && default_minutes=5
  local minutes="${TRAIN_MINUTES:-$default_minutes}"
  local run_dir="${RUN_DIR:-$ROOT/runs/paper_$scenario-$(date +%Y%m%d-%H%M%S)}"
  local config="$ROOT/deploy/configs/paper_$scenario.textproto"
  "$BUILD_DIR/bin/flotilla" train --config "$ROOT/deploy/configs/experiment_paper_$scenario.textproto" \
    --actors 2 --minutes "$minutes" --run-dir "$run_dir"
  log "evaluating the learned policy and the APF baseline on the same 500 episodes"
  "$BUILD_DIR/bin/flotilla" eval --policy "$run_dir/policy.pb" --config "$config" --episodes 500 --seed 1
  "$BUILD_DIR/bin/flotilla" eval --controller apf --config "$config" --episodes 500 --seed 1
}

# A job file of deploy/jobs/ (tools/job/): runs, evaluations, results.md and figures in
# JOB_DIR; resumable, so an interrupted job continues where it stopped.
job() {
  local name="$1" file="$ROOT/deploy/jobs/$1.textproto"
  [ -f "$file" ] || { log "job: no $file (the jobs: $(cd "$ROOT/deploy/jobs" && ls *.textproto | sed 's/\.textproto//' | tr '\n' ' '))"; exit 2; }
  # shellcheck disable=SC2086
  "$BUILD_DIR/bin/flotilla" job "$file" --out "${JOB_DIR:-$ROOT/runs/$name}" ${JOB_ARGS:-}
}

# libFuzzer on every parser of outside input (tests/fuzz/), each target for SECONDS, in
# build-fuzz/ (clang-14, ASan + UBSan, every library instrumented). Corpora grow in
# build-fuzz/corpus/TARGET, seeded from deploy/configs/ (text), make_fuzz_seeds (binary
# formats) and tests/fuzz/regressions/ (inputs of crashes found and fixed); a crash, leak or
# timeout leaves its input in build-fuzz/findings/TARGET/ and fails the verb.
fuzz() {
  local seconds="${1:-600}" dir="${FUZZ_DIR:-$ROOT/build-fuzz}"
  [[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { log "fuzz: SECONDS must be a positive number, got '$seconds'"; exit 2; }
  local missing=()
  for p in clang-14 libfuzzer-14-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ "${#missing[@]}" -gt 0 ]; then
    [ "$(id -u)" -eq 0 ] || { log "fuzz: missing ${missing[*]}; run as root"; exit 1; }
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
  fi
  local flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
  CC=clang-14 CXX=clang++-14 cmake -S "$ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DFLOTILLA_FUZZ=ON "-DCMAKE_C_FLAGS=$flags" "-DCMAKE_CXX_FLAGS=$flags" >/dev/null
  cmake --build "$dir" -j "$JOBS" --target fuzz_all
  local targets=(scenario_text_fuzz experiment_text_fuzz transition_batch_fuzz policy_weights_fuzz
    policy_file_fuzz replay_file_fuzz checkpoint_manifest_fuzz ingest_journal_fuzz)
  for t in "${targets[@]}"; do mkdir -p "$dir/corpus/$t" "$dir/findings/$t"; done
  cp "$ROOT"/deploy/configs/paper_*.textproto "$ROOT"/deploy/configs/mpe_*.textproto \
    "$dir/corpus/scenario_text_fuzz/" 2>/dev/null || true
  cp "$ROOT"/deploy/configs/experiment_*.textproto "$dir/corpus/experiment_text_fuzz/"
  "$dir/bin/make_fuzz_seeds" "$dir/corpus"
  cp "$ROOT"/tests/fuzz/regressions/policy_file_* "$dir/corpus/policy_file_fuzz/"
  local failed=0 summary=()
  for t in "${targets[@]}"; do
    log "fuzz: $t for $seconds s"
    local out="$dir/findings/$t/log.txt" rc=0
    FUZZ_CHECKPOINT_FILES="$dir/corpus/checkpoint_files" ASAN_OPTIONS=detect_leaks=1 "$dir/bin/$t" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$dir/findings/$t/" \
      "$dir/corpus/$t" >"$out" 2>&1 || rc=$?
    local execs
    execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$out" | tail -1)"
    summary+=("$t: ${execs:-?} executions in $seconds s, exit $rc, corpus $(find "$dir/corpus/$t" -type f | wc -l) inputs")
    if [ "$rc" -ne 0 ]; then
      failed=1
      log "fuzz: $t FOUND something (exit $rc): $(grep -m1 -E 'ERROR|SUMMARY|deadly|timeout' "$out")"
      log "  input: $(ls "$dir/findings/$t" | grep -v log.txt | head -1); log: $out"
    fi
  done
  printf '%s\n' "${summary[@]}"
  [ "$failed" -eq 0 ] || exit 1
}

# The suite built with ASan + UBSan in build-asan/. A report from our code fails its test;
# deploy/sanitizers/*.supp hold the only suppressions, each for third-party code with its
# reason. CTEST_ARGS adds ctest arguments.
test_asan() {
  local dir="$ROOT/build-asan" flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined"
  cmake -S "$ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_C_FLAGS=$flags -fno-omit-frame-pointer" "-DCMAKE_CXX_FLAGS=$flags -fno-omit-frame-pointer" \
    "-DCMAKE_EXE_LINKER_FLAGS=$flags" >/dev/null
  cmake --build "$dir" -j "$JOBS"
  local supp="$ROOT/deploy/sanitizers"
  # shellcheck disable=SC2086
  (cd "$dir" &&
    ASAN_OPTIONS="detect_leaks=1" LSAN_OPTIONS="suppressions=$supp/lsan.supp" \
      UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp" \
      ctest --output-on-failure -j "$JOBS" ${CTEST_ARGS:-})
}

# The suite built with ThreadSanitizer in build-tsan/. deploy/sanitizers/tsan.supp holds the
# only suppressions (third-party code, each with its reason) and says why the options below
# are set; TSAN_CTEST_ARGS (default: leave out MpeGoldenTest, which crashes inside
# libprotobuf's Map under TSan; the `long` tests, minutes of training that cannot reach their
# learning targets at TSan's speed; and the 5-second shutdown bound of a vanished interface,
# whose deliberate _exit TSan reports as a thread leak; see the README) and CTEST_ARGS add
# ctest arguments.
test_tsan() {
  local dir="$ROOT/build-tsan" flags="-fsanitize=thread"
  cmake -S "$ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_C_FLAGS=$flags" "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_EXE_LINKER_FLAGS=$flags" >/dev/null
  cmake --build "$dir" -j "$JOBS"
  # shellcheck disable=SC2086
  (cd "$dir" &&
    TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:ignore_interceptors_accesses=1:suppressions=$ROOT/deploy/sanitizers/tsan.supp" \
      ctest --output-on-failure -j "$JOBS" ${TSAN_CTEST_ARGS--E MpeGoldenTest|SigtermEndsAnActorWithin -LE long} ${CTEST_ARGS:-})
}

# The chaos soak: `flotilla soak` (tools/chaos/soak_command.cc) on paper_2usv with 3 actors.
soak() {
  local minutes="${1:-15}" out="${SOAK_DIR:-$ROOT/runs/soak-$(date +%Y%m%d-%H%M%S)}"
  [ "$(id -u)" -eq 0 ] || { log "soak: needs root (network namespaces for the cut link)"; exit 1; }
  "$BUILD_DIR/bin/flotilla" soak --config "$ROOT/deploy/configs/experiment_paper_2usv.textproto" \
    --actors 3 --minutes "$minutes" --run-dir "$out" --chaos-seed "${SOAK_SEED:-1}" --json
}

case "${1:-}" in
  setup) setup ;;
  build) build ;;
  test) setup; build; run_tests ;;
  train) setup; build; train "${2:-2usv}" ;;
  job) setup; build; job "${2:?job: name a file of deploy/jobs/, e.g. deploy/run.sh job paper}" ;;
  paper) setup; build; job paper ;;
  fleet) setup; build; job fleet ;;
  any-fleet) setup; build; job any_fleet ;;
  fuzz) setup; fuzz "${2:-600}" ;;
  test-asan) setup; test_asan ;;
  test-tsan) setup; test_tsan ;;
  soak) setup; build; soak "${2:-15}" ;;
  bench) setup; build; job bench ;;
  *)
    awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "${BASH_SOURCE[0]}"
    [ -n "${1:-}" ] && { log "unknown verb '$1'"; exit 2; }
    exit 2
    ;;
esac
