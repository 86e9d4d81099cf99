#!/usr/bin/env bash
# Flotilla set-up and entry points, for a fresh Debian 12 machine (run as root to install).
#   deploy/run.sh setup   install the Debian packages the project needs (idempotent)
#   deploy/run.sh build   configure and build (Release, ccache when present) into build/
#   deploy/run.sh test    setup + build + the whole test suite (ctest)
#   deploy/run.sh train [SCENARIO]   setup + build + train SCENARIO (2usv, 3usv or 4usv;
#                         default 2usv) on this box, then evaluate it next to APF
#   deploy/run.sh paper   setup + build + the paper's Figures 3-7 and result tables (>= 3
#                         training seeds per curve) in PAPER_DIR
#   deploy/run.sh fleet   setup + build + the fleet-size job: experiment_mixed_fleet (one shared
#                         policy on 2-4 USVs) for each of FLEET_SEEDS, then that policy and APF
#                         on every K from 2 to 8 (500 episodes each) and a K = 8 trajectory, in
#                         FLEET_DIR
#   deploy/run.sh any-fleet   setup + build + experiment_any_fleet (one set-based policy on
#                         K = 2..8) for each of ANY_SEEDS, then it and APF on paper_Kusv for
#                         every K and on the held-out corner and side layouts, in ANY_DIR
#   deploy/run.sh fuzz [SECONDS]   every libFuzzer target of tests/fuzz for SECONDS each
#                         (default 600), in FUZZ_DIR (default build-fuzz/); fails on a finding
#   deploy/run.sh test-asan   setup + the suite built with ASan + UBSan, in build-asan/
#   deploy/run.sh test-tsan   setup + the suite built with ThreadSanitizer, in build-tsan/
#   deploy/run.sh bench   setup + build + every benchmark in one sitting: one table (medians
#                         of BENCH_RUNS, default 5) and the fleet-size table K = 2..16
#                         (BENCH_JSON=1: also their --json lines)
#   deploy/run.sh soak [MINUTES]   setup + build + the chaos soak (root): flotilla train of
#                         paper_2usv with 3 actors for MINUTES (default 15) while actors and the
#                         learner are SIGKILLed and an actor host's link is cut, then the books
#                         and the policy against the target, in SOAK_DIR
# Environment: BUILD_DIR (default <repo>/build), JOBS (default: number of cores),
#   CTEST_ARGS (extra ctest arguments, e.g. "-LE long" to skip long tests),
#   TRAIN_MINUTES (default 5 for 2usv, 15 for 3usv and 4usv), RUN_DIR (default
#   runs/paper_<K>usv-<time>); PAPER_DIR (default runs/paper-<time>), PAPER_SEEDS (default
#   "1 2 3"), PAPER_MINUTES_2USV (default 1.5), PAPER_MINUTES_3USV (default 11),
#   PAPER_MINUTES_4USV (default 13.5: three curriculum stages),
#   PAPER_KEEP_CHECKPOINTS (set: keep each run's checkpoint; default: removed when it ends),
#   PAPER_OBSTACLE_BASELINES (set: also DDPG and REINFORCE on the obstacle scenarios;
#   PAPER_BASELINE_FLEETS, default "3 4", says on which of paper_3usv and paper_4usv);
#   SOAK_DIR (default runs/soak-<time>), SOAK_SEED (the kill timetable's, default 1);
#   FLEET_DIR (default runs/fleet-<time>), FLEET_SEEDS (default "1 2 3"), FLEET_MINUTES
#   (default 26: three curriculum stages, each over the three fleet sizes); ANY_DIR
#   (default runs/any-fleet-<time>), ANY_SEEDS (default "1 2 3 4 5"), ANY_MINUTES (default 25).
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
  libprotobuf-dev protobuf-compiler
  libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libclang-rt-14-dev  # fuzzer/FuzzedDataProvider.h: every build compiles the fuzz targets
  libssl-dev openssl
  libcairo2-dev
  nlohmann-json3-dev libspdlog-dev
  gnuplot-nox jq
  iproute2 libyaml-cpp-dev prometheus prometheus-cpp-dev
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

# One training run of the paper job, logged to its own file; skipped when it already ended
# (its policy.pb and final metrics are there), so an interrupted job continues.
paper_run() {
  local experiment="$1" seed="$2" minutes="$3" run_dir="$4"
  if [ -f "$run_dir/done" ]; then
    log "  $run_dir: done before, kept"
    return 0
  fi
  rm -rf "$run_dir"
  mkdir -p "$run_dir"
  log "  $(basename "$run_dir"): $minutes min"
  "$BUILD_DIR/bin/flotilla" train --config "$ROOT/deploy/configs/$experiment" --actors 2 \
    --seed "$seed" --minutes "$minutes" --run-dir "$run_dir" >"$run_dir/train.log" 2>&1 ||
    { log "training failed: see $run_dir/train.log"; tail -3 "$run_dir/train.log" >&2; exit 1; }
  # The figures and tables need policy.pb and metrics.csv only; a checkpoint with its replay
  # table is up to a GB per stage.
  [ -n "${PAPER_KEEP_CHECKPOINTS:-}" ] || rm -rf "$run_dir/checkpoint" "$run_dir"/stage-*/checkpoint
  touch "$run_dir/done"
}

# Comma-separated run folders of one curve: DIR/<name>-s<seed> for every seed.
runs_of() {
  local name="$1" list=""
  for seed in $SEEDS; do list="$list${list:+,}$RUNS/$name-s$seed"; done
  echo "$list"
}

# One markdown table row per controller from `flotilla eval --json` lines (the last line of
# several policies is their IQM and 95% CI). EVAL_JSON=FILE also keeps those lines in FILE.
eval_rows() {
  local scenario="$1"
  shift
  "$BUILD_DIR/bin/flotilla" eval "$@" --config "$ROOT/deploy/configs/$scenario.textproto" \
    --episodes 500 --seed 1 --json | tee "${EVAL_JSON:-/dev/null}" |
    jq -r --arg s "$scenario" '
      def f: if . < 0 then "-" + (-. | f)
             else (. * 1000 | round) as $v | "\($v / 1000 | floor).\($v % 1000 + 1000 | tostring | .[1:])"
             end;
      if .aggregate == "iqm" then
        "| \($s) | learned, IQM [95% CI] over \(.policies) seeds | \(.success_rate_iqm|f) [\(.success_rate_ci_low|f), \(.success_rate_ci_high|f)] | \(.usv_collision_rate_iqm|f) [\(.usv_collision_rate_ci_low|f), \(.usv_collision_rate_ci_high|f)] | \(.obstacle_collision_rate_iqm|f) [\(.obstacle_collision_rate_ci_low|f), \(.obstacle_collision_rate_ci_high|f)] | \(.obstacle_critical_rate_iqm|f) | \(.mean_return_iqm|f) [\(.mean_return_ci_low|f), \(.mean_return_ci_high|f)] |"
      else
        "| \($s) | \(.controller | sub(".*/runs/"; "") | sub("/policy.pb"; "")) | \(.success_rate|f) | \(.usv_collision_rate|f) | \(.obstacle_collision_rate|f) | \(.obstacle_critical_rate|f) | \(.mean_return|f) |"
      end'
}

# One policy file per seed of run <name>: policy.pb (the last weights) unless another is named.
policies_of() {
  local name="$1" file="${2:-policy.pb}"
  for seed in $SEEDS; do echo "$RUNS/$name-s$seed/$file"; done
}

paper() {
  local out="${PAPER_DIR:-$ROOT/runs/paper-$(date +%Y%m%d-%H%M%S)}"
  local m2="${PAPER_MINUTES_2USV:-1.5}" m3="${PAPER_MINUTES_3USV:-11}" m4="${PAPER_MINUTES_4USV:-13.5}"
  SEEDS="${PAPER_SEEDS:-1 2 3}"
  RUNS="$out/runs"
  local bin="$BUILD_DIR/bin/flotilla" started=$SECONDS
  mkdir -p "$RUNS"
  log "paper: seeds $SEEDS; runs of $m2 (2 USVs), $m3 (3) and $m4 (4) min; output in $out"
  log "Figure 3: MADDPG, DDPG and REINFORCE on paper_2usv"
  for seed in $SEEDS; do
    paper_run experiment_paper_2usv.textproto "$seed" "$m2" "$RUNS/2usv-maddpg-s$seed"
    paper_run experiment_paper_2usv_ddpg.textproto "$seed" "$m2" "$RUNS/2usv-ddpg-s$seed"
    paper_run experiment_paper_2usv_reinforce.textproto "$seed" "$m2" "$RUNS/2usv-reinforce-s$seed"
  done
  log "Figures 4-6: MADDPG on paper_3usv and paper_4usv (curriculum in the experiment files)"
  for seed in $SEEDS; do
    paper_run experiment_paper_3usv.textproto "$seed" "$m3" "$RUNS/3usv-maddpg-s$seed"
    paper_run experiment_paper_4usv.textproto "$seed" "$m4" "$RUNS/4usv-maddpg-s$seed"
  done
  if [ -n "${PAPER_OBSTACLE_BASELINES:-}" ]; then
    log "the Figure 3 comparison on paper_3usv and paper_4usv (DDPG, REINFORCE)"
    for seed in $SEEDS; do
      for k in ${PAPER_BASELINE_FLEETS:-3 4}; do
        local mk="$m3"
        [ "$k" = 4 ] && mk="$m4"
        paper_run "experiment_paper_${k}usv_ddpg.textproto" "$seed" "$mk" "$RUNS/${k}usv-ddpg-s$seed"
        paper_run "experiment_paper_${k}usv_reinforce.textproto" "$seed" "$mk" \
          "$RUNS/${k}usv-reinforce-s$seed"
      done
    done
  fi
  log "figures"
  local algos=(--curve "MADDPG=$(runs_of 2usv-maddpg)" --curve "DDPG=$(runs_of 2usv-ddpg)"
    --curve "REINFORCE=$(runs_of 2usv-reinforce)")
  local fleets=(--curve "2 USVs=$(runs_of 2usv-maddpg)" --curve "3 USVs=$(runs_of 3usv-maddpg)"
    --curve "4 USVs=$(runs_of 4usv-maddpg)")
  "$bin" plot "${algos[@]}" --x actor_episodes --logx --y eval_mean_return --ylabel "return per USV" \
    --title "Figure 3: reward per episode, 2 USVs (evaluation, held-out seeds)" --out "$out/fig3_reward_2usv.png"
  "$bin" plot "${algos[@]}" --x wall_s --y eval_mean_return --ylabel "return per USV" \
    --title "Figure 3 (wall clock): reward, 2 USVs" --out "$out/fig3_reward_2usv_wall.png"
  "$bin" plot "${fleets[@]}" --x actor_episodes --y eval_usv_collision_rate \
    --ylabel "share of episodes with a USV-USV collision" \
    --title "Figure 4: USV collision rate per episode (evaluation)" --out "$out/fig4_usv_collisions.png"
  "$bin" plot --curve "3 USVs=$(runs_of 3usv-maddpg)" --curve "4 USVs=$(runs_of 4usv-maddpg)" \
    --x actor_episodes --y critical_area_rate_total \
    --ylabel "share of all training episodes so far" \
    --title "Figure 5: obstacle critical-area intrusions, in total" --out "$out/fig5_critical_area.png"
  "$bin" plot "${fleets[@]}" --x actor_episodes --y eval_mean_return --ylabel "return per USV" \
    --title "Figure 6: reward per episode, 2-4 USVs (evaluation)" --out "$out/fig6_reward_fleets.png"
  if [ -n "${PAPER_OBSTACLE_BASELINES:-}" ]; then
    for k in ${PAPER_BASELINE_FLEETS:-3 4}; do
      "$bin" plot --curve "MADDPG=$(runs_of ${k}usv-maddpg)" --curve "DDPG=$(runs_of ${k}usv-ddpg)" \
        --curve "REINFORCE=$(runs_of ${k}usv-reinforce)" --x actor_episodes --logx \
        --y eval_mean_return --ylabel "return per USV" \
        --title "Figure 3 on paper_${k}usv: reward per episode" --out "$out/fig3_reward_${k}usv.png"
    done
  fi
  for k in 2 3 4; do
    "$bin" render --policy "$RUNS/${k}usv-maddpg-s1/policy.pb" \
      --config "$ROOT/deploy/configs/paper_${k}usv.textproto" --seed 2 --out "$out/fig7_${k}usv.png"
  done
  log "tables: 500 evaluation episodes from seed 1, learned policies (one per seed) and APF"
  local table="$out/results.md"
  local header="| scenario | controller | success | USV collision | obstacle collision | obstacle critical area | mean return |
| --- | --- | --- | --- | --- | --- | --- |"
  {
    echo "# Paper results ($(date -u +%Y-%m-%d), seeds: $SEEDS)"
    echo
    echo "Rates are shares of the 500 episodes in which the event happened at least once."
    echo
    echo "## Trained scenarios"
    echo
    echo "$header"
    for algo in maddpg ddpg reinforce; do
      # shellcheck disable=SC2046
      eval_rows paper_2usv --policy $(policies_of "2usv-$algo") | sed "s/| learned,/| $algo,/"
    done
    eval_rows paper_2usv --controller apf
    for k in 3 4; do
      # shellcheck disable=SC2046
      for algo in maddpg ddpg reinforce; do
        [ -f "$RUNS/${k}usv-$algo-s${SEEDS%% *}/policy.pb" ] || continue
        # shellcheck disable=SC2046
        eval_rows "paper_${k}usv" --policy $(policies_of "${k}usv-$algo") | sed "s/| learned,/| $algo,/"
      done
      eval_rows "paper_${k}usv" --controller apf
    done
    echo
    echo "## Generalisation: variants never trained on"
    echo
    echo "$header"
    for k in 3 4; do
      for variant in more_dynamic fast_drift start_left; do
        # shellcheck disable=SC2046
        eval_rows "paper_${k}usv_$variant" --policy $(policies_of "${k}usv-maddpg") |
          sed "s/| learned,/| maddpg,/"
        eval_rows "paper_${k}usv_$variant" --controller apf
      done
    done
  } >"$table"
  log "done in $(((SECONDS - started) / 60)) min: $out (figures fig3-fig7 *.png, $table)"
}

# Issue 13: one policy for any fleet size. Trains the mixed-fleet experiment for each seed,
# then evaluates the policies (last weights, IQM over seeds; the learner's best pick is
# scored on K <= 4 only, so it is a second row) and APF on the same 500 episodes for every
# K from 2 to 8 (fleet_size/slots_Kusv observes paper_Kusv with the policy's layout; APF
# reads the world, so paper_Kusv gives it the same episodes), and renders K = 8.
fleet() {
  local out="${FLEET_DIR:-$ROOT/runs/fleet-$(date +%Y%m%d-%H%M%S)}" minutes="${FLEET_MINUTES:-26}"
  SEEDS="${FLEET_SEEDS:-1 2 3}"
  RUNS="$out/runs"
  local bin="$BUILD_DIR/bin/flotilla" started=$SECONDS k
  mkdir -p "$RUNS"
  log "fleet: seeds $SEEDS, $minutes min each; output in $out"
  for seed in $SEEDS; do paper_run experiment_mixed_fleet.textproto "$seed" "$minutes" "$RUNS/mixed-s$seed"; done
  local table="$out/results.md" curve="$out/fleet_size.dat"
  {
    echo "# One policy for any fleet size ($(date -u +%Y-%m-%d), seeds: $SEEDS)"
    echo
    echo "Trained on fleets of 2, 3 and 4 USVs at once (fleet_size/mixed_2_4usv: paper_{2,3,4}usv," \
      "paper_{3,4}usv_open, paper_4usv_dense; each USV sees its 2 nearest other USVs and targets); 500 episodes from" \
      "seed 1 per scenario. The shared policy is each seed's last weights (policy.pb); best_policy.pb (its best" \
      "evaluation on the mix, K <= 4 only) follows as a second IQM row."
    echo
    echo "| scenario | controller | success | USV collision | obstacle collision | obstacle critical area | mean return |"
    echo "| --- | --- | --- | --- | --- | --- | --- |"
    for k in 2 3 4 5 6 7 8; do
      # shellcheck disable=SC2046
      EVAL_JSON="$out/policy_$k.json" eval_rows "fleet_size/slots_${k}usv" --policy $(policies_of mixed) |
        sed "s/| learned,/| shared policy (last weights),/"
      # shellcheck disable=SC2046
      eval_rows "fleet_size/slots_${k}usv" --policy $(policies_of mixed best_policy.pb) | tail -1 |
        sed "s/| learned,/| shared policy (best evaluated),/"
      EVAL_JSON="$out/apf_$k.json" eval_rows "paper_${k}usv" --controller apf
    done
    # Open water, which the final stage keeps training on: what the policy kept of stage 1.
    for k in 3 4; do
      # shellcheck disable=SC2046
      eval_rows "fleet_size/slots_${k}usv_open" --policy $(policies_of mixed) |
        tail -1 | sed "s/| learned,/| shared policy (last weights),/"
      eval_rows "paper_${k}usv_open" --controller apf
    done
  } >"$table"
  # Success and USV collisions against K from the table's evaluations: the policies' IQM
  # with its 95 % interval (the last line), and APF.
  echo "# K success_iqm ci_low ci_high apf_success usv_collision_iqm apf_usv_collision" >"$curve"
  for k in 2 3 4 5 6 7 8; do
    jq -rs --arg k "$k" '.[-2] as $p | .[-1] as $a |
      "\($k) \($p.success_rate_iqm // $p.success_rate) \($p.success_rate_ci_low // $p.success_rate) \($p.success_rate_ci_high // $p.success_rate) \($a.success_rate) \($p.usv_collision_rate_iqm // $p.usv_collision_rate) \($a.usv_collision_rate)"' \
      "$out/policy_$k.json" "$out/apf_$k.json" >>"$curve"
  done
  gnuplot <<GP
set terminal pngcairo size 960,600 enhanced font 'DejaVu Sans,11'
set output '$out/fleet_size.png'
set title 'One shared policy trained on 2-4 USVs, on fleets of 2 to 8 (500 episodes each)'
set xlabel 'USVs (K)'
set ylabel 'share of episodes'
set yrange [0:1.05]
set xtics 1
set key right center
set xrange [1.8:8.2]
set grid
plot '$curve' using 1:2:3:4 with yerrorlines lw 2 title 'shared policy: success (IQM, 95 % CI)', \
     '' using 1:5 with linespoints lw 2 title 'APF: success', \
     '' using 1:6 with linespoints dt 2 lw 2 title 'shared policy: USV collision (IQM)', \
     '' using 1:7 with linespoints dt 2 lw 2 title 'APF: USV collision'
GP
  "$bin" render --policy "$RUNS/mixed-s${SEEDS%% *}/policy.pb" \
    --config "$ROOT/deploy/configs/fleet_size/slots_8usv.textproto" --seed 2 --out "$out/fig7_8usv.png"
  cat "$table"
  log "done in $(((SECONDS - started) / 60)) min: $out ($table, fleet_size.png, fig7_8usv.png)"
}

# Worst seed's success in an `eval --json` file of several policies (every line but the IQM).
worst_seed() { jq -rs '[.[] | select(.aggregate != "iqm") | .success_rate] | min' "$1"; }

# The any-fleet job: experiment_any_fleet (one set-based policy, K = 2..8, paper and drawn
# layouts) for each of ANY_SEEDS, then its last weights, its target actor and its best
# evaluated policy on paper_Kusv for K = 2..8 and on the held-out corner and side layouts
# for K = 4, 6, 8, each beside APF on the same 500 episodes; the table, the curve of success
# against K with each seed's curve, and success against wall time.
any_fleet() {
  local out="${ANY_DIR:-$ROOT/runs/any-fleet-$(date +%Y%m%d-%H%M%S)}" minutes="${ANY_MINUTES:-25}"
  SEEDS="${ANY_SEEDS:-1 2 3 4 5}"
  RUNS="$out/runs"
  local started=$SECONDS k file label
  mkdir -p "$RUNS"
  log "any-fleet: seeds $SEEDS, $minutes min each; output in $out"
  for seed in $SEEDS; do paper_run experiment_any_fleet.textproto "$seed" "$minutes" "$RUNS/any-s$seed"; done
  local table="$out/results.md" curve="$out/success_vs_k.dat"
  {
    echo "# One set-based policy for K = 2 to 8 ($(date -u +%Y-%m-%d), seeds: $SEEDS, $minutes min each)"
    echo
    echo "Trained over a curriculum (K = 2-4 in open water, 2-6, then 2-8) on paper_Kusv and on drawn layouts (layouts/random_Kusv); 500" \
      "episodes from seed 1 per scenario, APF on the same episodes. Rows: each seed's last weights" \
      "(policy.pb), their IQM [95 % CI], then the IQM of the target actors (target_policy.pb) and of" \
      "the best evaluated versions (best_policy.pb); 'worst' is the worst seed's success (last weights)."
    echo
    echo "| scenario | controller | success | USV collision | obstacle collision | obstacle critical area | mean return |"
    echo "| --- | --- | --- | --- | --- | --- | --- |"
    for scenario in paper_2usv paper_3usv paper_4usv paper_5usv paper_6usv paper_7usv paper_8usv \
      corner_4usv side_4usv corner_6usv side_6usv corner_8usv side_8usv; do
      # shellcheck disable=SC2046
      EVAL_JSON="$out/policy_$scenario.json" eval_rows "any_fleet/$scenario" --policy $(policies_of any)
      echo "| any_fleet/$scenario | worst seed | $(worst_seed "$out/policy_$scenario.json") | | | | |"
      for file in target_policy.pb best_policy.pb; do
        label="${file%.pb}"
        # shellcheck disable=SC2046
        eval_rows "any_fleet/$scenario" --policy $(policies_of any "$file") | tail -1 |
          sed "s/| learned,/| $label,/"
      done
      file="$scenario"
      [[ "$scenario" == paper_* ]] || file="layouts/$scenario"
      EVAL_JSON="$out/apf_$scenario.json" eval_rows "$file" --controller apf
    done
  } >"$table"
  # K, IQM, CI, worst seed, APF success, then one column per seed.
  echo "# K success_iqm ci_low ci_high worst apf_success seed..." >"$curve"
  for k in 2 3 4 5 6 7 8; do
    jq -rs --arg k "$k" '(.[:-1] | map(select(.aggregate != "iqm"))) as $seeds |
      (.[:-1] | map(select(.aggregate == "iqm")) | .[0]) as $p | .[-1] as $a |
      "\($k) \($p.success_rate_iqm) \($p.success_rate_ci_low) \($p.success_rate_ci_high) \($seeds | map(.success_rate) | min) \($a.success_rate) \($seeds | map(.success_rate) | join(" "))"' \
      "$out/policy_paper_${k}usv.json" "$out/apf_paper_${k}usv.json" >>"$curve"
  done
  local n_seeds plots="" i=7
  n_seeds="$(wc -w <<<"$SEEDS")"
  for seed in $SEEDS; do
    plots="$plots, '' using 1:$i with lines lc rgb '#b0b0b0' notitle"
    i=$((i + 1))
  done
  gnuplot <<GP
set terminal pngcairo size 960,600 enhanced font 'DejaVu Sans,11'
set output '$out/success_vs_k.png'
set title 'One set-based policy trained on K = 2-8, on paper_Kusv ($n_seeds seeds, 500 episodes each)' noenhanced
set xlabel 'USVs (K)'
set ylabel 'success rate'
set yrange [0:1.05]
set xtics 1
set key right bottom
set grid
plot '$curve' using 1:2:3:4 with yerrorlines lw 2 title 'policy: IQM, 95 % CI', \
     '' using 1:5 with linespoints lw 2 dt 2 title 'worst seed', \
     '' using 1:6 with linespoints lw 2 title 'APF'$plots
GP
  # Success against wall time: each seed's learner evaluations over every stage (each stage's
  # metrics.csv starts its clock at 0, so a stage starts where the one before it ended).
  for seed in $SEEDS; do
    awk -F, 'FNR == 1 { base += last; last = 0; delete c; for (i = 1; i <= NF; ++i) c[$i] = i; next }
      { last = $c["wall_s"] }
      $c["eval_success_rate"] != "" { print (base + $c["wall_s"]) / 60, $c["eval_success_rate"] }' \
      "$RUNS/any-s$seed"/stage-*/metrics.csv "$RUNS/any-s$seed/metrics.csv" >"$out/wall_s$seed.dat"
  done
  plots=""
  for seed in $SEEDS; do plots="$plots${plots:+, }'$out/wall_s$seed.dat' using 1:2 with lines lw 2 title 'seed $seed'"; done
  gnuplot <<GP
set terminal pngcairo size 960,600 enhanced font 'DejaVu Sans,11'
set output '$out/success_vs_time.png'
set title 'Learner evaluations during training (the K = 2-8 training mix, 700 episodes each)'
set xlabel 'wall time (min)'
set ylabel 'success rate'
set yrange [0:1.05]
set key right bottom
set grid
plot $plots
GP
  cat "$table"
  log "done in $(((SECONDS - started) / 60)) min: $out ($table, success_vs_k.png, success_vs_time.png)"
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

# Every benchmark in one sitting, two tables (and, with BENCH_JSON set, the
# benchmarks' own --json lines): learner updates/s next to the GEMM limit measured in the
# same run, transport beside ddsperf at the same sample size (each run the median second
# after the first, as ddsperf reports), simulator and actor env-steps/s, each the median of
# BENCH_RUNS (default 5: single 3-second sim runs here swing between 8.4 and 11.6 M); then
# the cost against fleet size K = 2, 4, 8, 16 (deploy/configs/fleet/).
bench() {
  local bin="$BUILD_DIR/bin/flotilla" cfg="$ROOT/deploy/configs" out runs="${BENCH_RUNS:-5}" i k s
  out="$(mktemp -d)"
  for i in $(seq "$runs"); do
    log "bench $i/$runs: learner (K 3, obs 18, batch 1024, 2 workers)"
    "$bin" bench learner --agents 3 --obs 18 --batch 1024 --threads 2 --seconds 5 --json >>"$out/learner.json"
    log "bench $i/$runs: transport (2 actors, mpe_simple_spread) and ddsperf"
    "$bin" bench transport --actors 2 --config "$cfg/mpe_simple_spread.textproto" --seconds 4 --json >>"$out/transport.json"
  done
  for s in mpe_simple_spread paper_4usv; do
    for i in $(seq "$runs"); do
      log "bench $i/$runs: sim and actor, $s"
      "$bin" bench sim --config "$cfg/$s.textproto" --envs 256 --seconds 3 --json >>"$out/sim_$s.json"
      "$bin" bench actor --config "$cfg/$s.textproto" --envs 256 --seconds 3 --json >>"$out/actor_$s.json"
    done
  done
  for k in 2 4 8 16; do
    log "bench: fleet of $k (sim, actor, learner at batch 1024)"
    "$bin" bench sim --config "$cfg/fleet/fleet_${k}usv.textproto" --envs 256 --seconds 3 --json >>"$out/fleet.json"
    "$bin" bench actor --config "$cfg/fleet/fleet_${k}usv.textproto" --envs 256 --seconds 3 --json >"$out/fleet_actor.json"
    cat "$out/fleet_actor.json" >>"$out/fleet.json"
    # The wire bytes at actor.envs' default (16 envs in turn: most next_obs are elided).
    "$bin" bench actor --config "$cfg/fleet/fleet_${k}usv.textproto" --envs 16 --seconds 0.5 --json >>"$out/fleet.json"
    "$bin" bench learner --agents "$k" --obs "$(jq .obs_dim "$out/fleet_actor.json")" --batch 1024 --threads 2 --seconds 5 --json >>"$out/fleet.json"
  done
  [ -n "${BENCH_JSON:-}" ] && cat "$out"/learner.json "$out"/transport.json "$out"/sim_*.json "$out"/actor_*.json "$out"/fleet.json
  jq -rs '
    def median: sort | .[length / 2 | floor];
    def m: . / 1e6 | . * 100 | round / 100 | tostring + " M";
    def all(f): map(f | round | tostring) | join(", ");
    (.[0]) as $l | (.[1]) as $t | (.[2]) as $sm | (.[3]) as $s4 | (.[4]) as $am | (.[5]) as $a4 |
    ($t | map(.megabytes_per_s / .ddsperf_megabytes_per_s * 100)) as $pct |
    ($t | map(.whole_window_transitions_per_s / .transitions_per_s * .megabytes_per_s / .ddsperf_megabytes_per_s * 100)) as $whole |
    "| benchmark | measured (median) | reference, same run |",
    "| --- | --- | --- |",
    "| learner K=3 obs 18 batch 1024, 2 workers | \($l | map(.updates_per_s) | median | round) updates/s (runs: \($l | all(.updates_per_s))), \($l | map(.gflops) | median | round) GFLOP/s | GEMM limit \($l | map(.gemm_limit_gflops) | median | round) GFLOP/s = \($l | map(.limit_updates_per_s) | median | round) updates/s |",
    "| transport 2 actors -> 1 ingest | \($t | map(.transitions_per_s) | median | m) transitions/s, \($t | map(.megabytes_per_s) | median | round) MB/s | ddsperf \($t | map(.ddsperf_megabytes_per_s) | median | round) MB/s at \($t[0].sample_bytes) bytes: \($pct | median | round) % (runs: \($pct | all(.)) %; over the whole window instead of the median second: \($whole | median | round) %) |",
    "| sim mpe_simple_spread, one core | \($sm | map(.env_steps_per_s) | median | m) env-steps/s | |",
    "| sim paper_4usv, one core | \($s4 | map(.env_steps_per_s) | median | m) env-steps/s | |",
    "| actor mpe_simple_spread, one core | \($am | map(.env_steps_per_s) | median | m) env-steps/s | |",
    "| actor paper_4usv, one core | \($a4 | map(.env_steps_per_s) | median | m) env-steps/s | |"
  ' <(jq -s . "$out/learner.json") <(jq -s . "$out/transport.json") \
    <(jq -s . "$out/sim_mpe_simple_spread.json") <(jq -s . "$out/sim_paper_4usv.json") \
    <(jq -s . "$out/actor_mpe_simple_spread.json") <(jq -s . "$out/actor_paper_4usv.json")
  echo
  jq -rs '
    def m: . / 1e6 | . * 100 | round / 100 | tostring + " M";
    "| K | obs per USV | sim env-steps/s | actor env-steps/s (256 envs) | bytes per transition (16 envs) | learner updates/s (batch 1024, 2 workers) |",
    "| --- | --- | --- | --- | --- | --- |",
    (range(0; length; 4) as $i | .[$i] as $s | .[$i + 1] as $a | .[$i + 2] as $w | .[$i + 3] as $l |
      "| \($s.usvs) | \($a.obs_dim) | \($s.env_steps_per_s | m) | \($a.env_steps_per_s | m) | \($w.bytes_per_transition | round) (full \($a.usvs * (2 * $a.obs_dim + 3) * 4 + 2 * $a.usvs)) | \($l.updates_per_s | round) |")
  ' "$out/fleet.json"
  rm -rf "$out"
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
  paper) setup; build; paper ;;
  fleet) setup; build; fleet ;;
  any-fleet) setup; build; any_fleet ;;
  fuzz) setup; fuzz "${2:-600}" ;;
  test-asan) setup; test_asan ;;
  test-tsan) setup; test_tsan ;;
  soak) setup; build; soak "${2:-15}" ;;
  bench) setup; build; bench ;;
  *)
    sed -n '2,40p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
    [ -n "${1:-}" ] && { log "unknown verb '$1'"; exit 2; }
    exit 2
    ;;
esac
