#!/usr/bin/env bash
# Runs every libFuzzer target of fuzz/: first every input of
# fuzz/regressions/<target>/ once (inputs that once crashed or hung), then
# fuzzing from the seed corpus (the shipped files, fuzz/README.md). Prints
# one summary line per target; exits 1 on any crash, leak, timeout or
# out-of-memory (the input is kept in BUILD/fuzz-artifacts/<target>/).
#   fuzz/run.sh BUILD SECONDS [TARGET...]   explore: SECONDS per target, a
#       random libFuzzer seed (FUZZ_SEED=N fixes it), the corpus kept in
#       BUILD/fuzz-corpus/<target>/
#   fuzz/run.sh BUILD ci [TARGET...]        the CI step: FUZZ_CI_SECONDS
#       (default 60) per target, libFuzzer's -seed=1 (FUZZ_SEED), a fresh
#       corpus of the seeds only (BUILD/fuzz-ci-corpus/<target>/)
#   fuzz/run.sh BUILD runs [TARGET...]      the same, bounded by executions
#       instead of time (ci_runs below, 15 to 37 CPU seconds each)
# The CI step is bounded by time, as the hardening acceptance asks (60 s per
# target on the seed corpus): a slower machine searches less, never fails
# for being slow (the per-input -timeout aside). The `runs` mode searches as
# much on any machine; there -max_total_time=600 is only a guard, and a
# target stopped by it is a failure. Neither is bit-reproducible: two runs
# of expression_fuzz with -seed=1 -runs=100000 from the same seeds kept 246
# and 266 corpus inputs (ft 1135 and 1188), so which inputs are tried can
# differ between runs; every crash leaves its input in
# BUILD/fuzz-artifacts/<target>/, which replays exactly.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1
seconds=$2
shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(world expression scenario suite crf_model dataset tracks)

# Executions per target in the `runs` mode (-runs=), the seed corpus included.
declare -A ci_runs=(
  [world]=20000 [expression]=1000000 [scenario]=15000
  [suite]=100000 [crf_model]=40000 [dataset]=10000 [tracks]=20000
)
ci_guard_seconds=600
ci_seconds=${FUZZ_CI_SECONDS:-60}

seed_dir() {  # seed_dir TARGET DIR: the shipped files that seed TARGET
  local t=$1 d=$2
  rm -rf "$d" && mkdir -p "$d"
  case $t in
    world) cp worlds/*.yaml "$d"/ ;;
    expression) cp fuzz/seeds/expression/* "$d"/ ;;
    scenario) for f in scenarios/*.yaml; do grep -q '^matrix:' "$f" || cp "$f" "$d"/; done ;;
    suite) cp scenarios/ci.yaml "$d"/ ;;  # the larger suites take seconds per input
    crf_model) cp detector/models/*.yaml "$d"/ ;;
    tracks) cp fuzz/seeds/tracks/* "$d"/ ;;
    dataset)
      local real=tests/data/real/tum_fr1_xyz_24 i=0
      for f in calibration.yaml odometry.txt rgb.txt; do
        { printf "\\x0$i"; cat "$real/$f"; } > "$d/$f"
        i=$((i + 1))
      done ;;
  esac
}

status=0
for t in "${targets[@]}"; do
  bin=$build/bin/${t}_fuzz
  seeds=$build/fuzz-seeds/$t
  corpus=$build/fuzz-corpus/$t
  case $seconds in ci|runs) corpus=$build/fuzz-ci-corpus/$t && rm -rf "$corpus" ;; esac
  artifacts=$build/fuzz-artifacts/$t/
  seed_dir "$t" "$seeds"
  mkdir -p "$corpus" "$artifacts"
  flags=(-timeout=20 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$artifacts")
  regressions=(fuzz/regressions/$t/*)
  if [ -e "${regressions[0]}" ]; then
    "$bin" "${flags[@]}" "${regressions[@]}" > "$build/fuzz-$t-regressions.log" 2>&1 ||
      { echo "fuzz $t: a regression input fails again (log $build/fuzz-$t-regressions.log)"; status=1; continue; }
  fi
  log=$build/fuzz-$t.log
  if [ "$seconds" = ci ]; then
    bound=(-seed="${FUZZ_SEED:-1}" -max_total_time="$ci_seconds")
    what="seed ${FUZZ_SEED:-1}, ${ci_seconds} s"
  elif [ "$seconds" = runs ]; then
    bound=(-seed="${FUZZ_SEED:-1}" -runs="${ci_runs[$t]}" -max_total_time="$ci_guard_seconds")
    what="seed ${FUZZ_SEED:-1}, ${ci_runs[$t]} runs"
  else
    bound=(-max_total_time="$seconds")
    [ -z "${FUZZ_SEED:-}" ] || bound+=(-seed="$FUZZ_SEED")
    what="${seconds} s${FUZZ_SEED:+, seed $FUZZ_SEED}"
  fi
  start=$(date +%s)
  if "$bin" "${flags[@]}" "${bound[@]}" -print_final_stats=1 "$corpus" "$seeds" > "$log" 2>&1; then
    elapsed=$(( $(date +%s) - start ))
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
    # libFuzzer's last status line: "cov:" edges covered, "ft:" features.
    cov=$(grep -E '^#[0-9]+' "$log" | tail -n 1 | grep -oE 'cov: [0-9]+ ft: [0-9]+' || echo 'cov: ? ft: ?')
    if [ "$seconds" = runs ] && [ "$runs" != "${ci_runs[$t]}" ]; then
      echo "fuzz $t: FAILED: stopped by the ${ci_guard_seconds} s guard after $runs of" \
           "${ci_runs[$t]} runs (this machine is far slower than expected; see $log)"
      status=1
      continue
    fi
    echo "fuzz $t: $what, $runs executions in $elapsed s, $cov, corpus $(ls "$corpus" | wc -l) files" \
         "(seeds $(ls "$seeds" | wc -l), regressions ${#regressions[@]}), no crash"
  else
    echo "fuzz $t: FAILED, see $log; input in $artifacts"
    tail -n 30 "$log"
    status=1
  fi
done
exit $status
