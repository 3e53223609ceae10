#!/usr/bin/env bash
# Sweep timing: trials/s of `vsrobust run experiments/order-of-magnitude.json` (or another
# experiment file) with 1 and 2 OpenMP threads, the 2-thread speed-up, and the peak resident set
# size at 10 000 and 100 000 trials. Prints a Markdown table at the end.
#
# Usage: scripts/bench_sweep.sh [--experiment FILE] [--trials N] [--no-build]
#                               [--baseline COMMIT [--rounds R] [--count N]] [--lanes [--rounds R]]
#   --experiment FILE
#                the experiment file swept (default experiments/order-of-magnitude.json).
#   --trials N   trials of the two timing runs (default 10000; e.g. 1000 for a quick check).
#                The RSS runs always use 10 000 and 100 000 trials.
#   --no-build   do not call scripts/build.sh (use the binary already in BUILD_DIR).
#   --baseline COMMIT
#                compare against the build of COMMIT instead of the RSS runs: COMMIT is checked
#                exported (git archive) under $BENCH_CACHE (default ${TMPDIR:-/tmp}), its
#                vsrobust and vsrobust_bench targets built in Release there (kept for the next
#                call), then both builds run the same sweep (this tree's experiment file) at 1
#                and 2 threads and the step benchmarks (BM_StepImage and every per-stage
#                benchmark both builds have, and this build's whole step in lanes,
#                BM_LanesStep*, per trial-step against the base's BM_StepImage), interleaved
#                base/this for R rounds (default 3).
#                Prints the medians and the ratios this/base: on a loaded machine only ratios
#                taken in one run mean anything.
#   --count N    with --baseline: also each build's instruction count for a sweep of N trials
#                on 1 thread (valgrind's callgrind; scripts/setup.sh valgrind installs it where
#                it is missing) and their ratio this/base: whether the code changed, apart from
#                where it lies (on this host placement alone moves a sweep by up to 10 %:
#                docs/performance.md, "Code placement").
#   --lanes      this build's sweep with the SIMD lanes off (VSROBUST_LANES=off: every trial
#                through simulate()) against on (the widest this processor runs), on 1 and 2
#                threads, interleaved for R rounds (default 3; off first in odd rounds, on first
#                in even ones), instead of the RSS runs. Prints the medians and the ratios
#                off/on of the CPU and the wall time (docs/performance.md).
# Environment: BUILD_DIR (default <repo>/build), passed on to scripts/build.sh.
#
# The RSS runs pass --set simulation.t_max=2 so that the 100 000-trial run is short: the
# memory of a sweep does not depend on t_max (the experiment records no trajectories), only
# its run time does, apart from simulate()'s per-thread ln V buffer (8 bytes per step:
# 0.3 MB per thread at t_max = 40 s). The timing runs use the experiment's t_max.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
export BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
EXPERIMENT="$ROOT/experiments/order-of-magnitude.json"

TRIALS=10000
BUILD=1
BASELINE=""
LANES_AB=0
ROUNDS=3
COUNT=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --trials)
      [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || { echo "bench_sweep.sh: --trials needs a positive integer" >&2; exit 2; }
      TRIALS="$2"; shift 2 ;;
    --trials=*)
      TRIALS="${1#--trials=}"
      [[ "$TRIALS" =~ ^[1-9][0-9]*$ ]] || { echo "bench_sweep.sh: --trials needs a positive integer" >&2; exit 2; }
      shift ;;
    --no-build) BUILD=0; shift ;;
    --experiment)
      [[ $# -ge 2 && -f "$2" ]] || { echo "bench_sweep.sh: --experiment needs an experiment file" >&2; exit 2; }
      EXPERIMENT="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift 2 ;;
    --baseline)
      [[ $# -ge 2 ]] || { echo "bench_sweep.sh: --baseline needs a commit" >&2; exit 2; }
      BASELINE="$2"; shift 2 ;;
    --lanes) LANES_AB=1; shift ;;
    --count)
      [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || { echo "bench_sweep.sh: --count needs a positive integer" >&2; exit 2; }
      COUNT="$2"; shift 2 ;;
    --rounds)
      [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || { echo "bench_sweep.sh: --rounds needs a positive integer" >&2; exit 2; }
      ROUNDS="$2"; shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "bench_sweep.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
RSS_TRIALS=(10000 100000)
RSS_TMAX=2
RSS_THREADS=2

# /usr/bin/time (GNU time) for the peak RSS; bash's `time` cannot report it.
command -v /usr/bin/time >/dev/null || "$ROOT/scripts/setup.sh"  # installs time among the rest
HAVE_GNU_TIME=0
if [[ -x /usr/bin/time ]] && /usr/bin/time -v true >/dev/null 2>&1; then HAVE_GNU_TIME=1; fi
if [[ $HAVE_GNU_TIME -eq 0 ]]; then
  echo "bench_sweep.sh: /usr/bin/time -v is not available: wall times only, no peak RSS" >&2
fi

if [[ $BUILD -eq 1 ]]; then
  echo "== building ($BUILD_DIR)" >&2
  "$ROOT/scripts/build.sh"
fi
VSROBUST="$BUILD_DIR/vsrobust"
[[ -x "$VSROBUST" ]] || { echo "bench_sweep.sh: no binary at $VSROBUST (build first)" >&2; exit 1; }

TMP="$(mktemp -d "${TMPDIR:-/tmp}/bench_sweep.XXXXXX")"
trap 'rm -rf "$TMP"' EXIT

# fresh_copy FILE NAME: a new copy of the executable FILE in $TMP, whose path it prints. Every
# executable is timed as a fresh copy: on a VM that reclaims pages (DAMON pageout), the file of
# an executable that had sat a while ran the same bytes up to 1.5x slower than a fresh copy of
# it, and one fresh copy ran a sweep 1.24x slower than the next (docs/performance.md, "The same
# bytes, 1.5x apart"): the --baseline rounds each take a new copy of both, so that such a copy
# is one round of the median's.
fresh_copy() {
  cp "$1" "$TMP/$2.new" && mv "$TMP/$2.new" "$TMP/$2" && echo "$TMP/$2"
}
VSROBUST_BUILT="$VSROBUST"
VSROBUST="$(fresh_copy "$VSROBUST" vsrobust)"

# run_sweep LABEL THREADS TRIALS [extra args...]: sets WALL (s), RSS_KB, CPU (user+sys, s).
run_sweep() {
  local label="$1" threads="$2" trials="$3"
  shift 3
  local cmd=("${BIN:-$VSROBUST}" run "$EXPERIMENT" -o "$TMP/x.h5" --force --quiet --threads "$threads" --trials "$trials" "$@")
  echo "== $label: ${cmd[*]}" >&2
  local t0 t1 rc=0
  t0=$(date +%s.%N)
  if [[ $HAVE_GNU_TIME -eq 1 ]]; then
    /usr/bin/time -v -o "$TMP/time.txt" "${cmd[@]}" >"$TMP/out.txt" 2>"$TMP/err.txt" || rc=$?
  else
    "${cmd[@]}" >"$TMP/out.txt" 2>"$TMP/err.txt" || rc=$?
  fi
  t1=$(date +%s.%N)
  if [[ $rc -ne 0 ]]; then
    echo "bench_sweep.sh: '$label' failed (exit $rc):" >&2
    cat "$TMP/err.txt" >&2
    exit 1
  fi
  WALL=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
  RSS_KB="n/a"
  CPU="n/a"
  if [[ $HAVE_GNU_TIME -eq 1 ]]; then
    RSS_KB=$(awk -F': ' '/Maximum resident set size/ { print $2 }' "$TMP/time.txt")
    CPU=$(awk -F': ' '/User time \(seconds\)/ { u = $2 } /System time \(seconds\)/ { s = $2 }
                      END { printf "%.2f", u + s }' "$TMP/time.txt")
  fi
  echo "   wall ${WALL} s, cpu ${CPU} s, peak RSS ${RSS_KB} kB" >&2
}

mib() { [[ "$1" == "n/a" ]] && echo "n/a" || awk -v k="$1" 'BEGIN { printf "%.1f", k / 1024 }'; }
rate() { awk -v n="$1" -v w="$2" 'BEGIN { printf "%.0f", (w > 0 ? n / w : 0) }'; }

cores() { [[ "$1" == "n/a" ]] && echo "n/a" || awk -v c="$1" -v w="$2" 'BEGIN { printf "%.2f", (w > 0 ? c / w : 0) }'; }

# --- --baseline: this build against COMMIT's, interleaved -------------------------------------
fastest() { tr ' ' '\n' | grep . | sort -g | head -1; }  # the least of a list of times
median() { sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) print "n/a"; else if (NR % 2) print v[(NR + 1) / 2]; else printf "%.6g\n", (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0 && a != "n/a") printf "%.3f", a / b; else print "n/a" }'; }
# speedup_table A B: the medians of the sweeps in WALLS and CPUS (keys A.threads, B.threads) on
# 1 and 2 threads, and B's speed-up over A.
speedup_table() {
  local a="$1" b="$2" threads aw bw ac bc
  echo "| threads | $a trials/s (wall) | $b trials/s (wall) | speed-up (wall) | $a cpu s | $b cpu s | speed-up (cpu) |"
  echo "|---:|---:|---:|---:|---:|---:|---:|"
  for threads in 1 2; do
    aw=$(tr ' ' '\n' <<<"${WALLS[$a.$threads]}" | grep . | median)
    bw=$(tr ' ' '\n' <<<"${WALLS[$b.$threads]}" | grep . | median)
    ac=$(tr ' ' '\n' <<<"${CPUS[$a.$threads]}" | grep . | median)
    bc=$(tr ' ' '\n' <<<"${CPUS[$b.$threads]}" | grep . | median)
    echo "| $threads | $(rate "$TRIALS" "$aw") | $(rate "$TRIALS" "$bw") | $(ratio "$aw" "$bw") | $ac | $bc | $(ratio "$ac" "$bc") |"
  done
  echo
  echo "(medians of $ROUNDS; speed-up = $a time / $b time; cpu = user + sys.)"
}

if [[ -n "$BASELINE" ]]; then
  SHA=$(git -C "$ROOT" rev-parse --verify "$BASELINE^{commit}" 2>/dev/null) ||
    { echo "bench_sweep.sh: --baseline: '$BASELINE' is not a commit of $ROOT" >&2; exit 2; }
  CACHE="${BENCH_CACHE:-${TMPDIR:-/tmp}}/vsrobust-baseline-${SHA:0:12}"
  if [[ ! -x "$CACHE/build/vsrobust" ]]; then
    echo "== building the baseline ${SHA:0:12} in $CACHE" >&2
    # An export of the commit's tree (git archive), not a worktree: nothing is registered in
    # this repository.
    if [[ ! -d "$CACHE/src" ]]; then
      mkdir -p "$CACHE/src.tmp"
      git -C "$ROOT" archive "$SHA" | tar -x -C "$CACHE/src.tmp"
      mv "$CACHE/src.tmp" "$CACHE/src"
    fi
    cmake -S "$CACHE/src" -B "$CACHE/build" -DCMAKE_BUILD_TYPE=Release -DVSROBUST_PYTHON=OFF >/dev/null
    cmake --build "$CACHE/build" -j"$(nproc)" --target vsrobust >&2
    cmake --build "$CACHE/build" -j"$(nproc)" --target vsrobust_bench >&2 ||
      echo "bench_sweep.sh: the baseline has no vsrobust_bench target: sweeps only" >&2
  fi
  BASE_BIN="$(fresh_copy "$CACHE/build/vsrobust" base_vsrobust)"
  BASE_BENCH="$CACHE/build/tests/bench/vsrobust_bench"
  THIS_BENCH="$BUILD_DIR/tests/bench/vsrobust_bench"
  [[ -x "$BASE_BENCH" ]] && BASE_BENCH="$(fresh_copy "$BASE_BENCH" base_vsrobust_bench)"
  [[ -x "$THIS_BENCH" ]] && THIS_BENCH="$(fresh_copy "$THIS_BENCH" vsrobust_bench)"

  declare -A WALLS CPUS
  for threads in 1 2; do
    for ((r = 1; r <= ROUNDS; ++r)); do
      for who in base this; do
        if [[ $who == base ]]; then
          BIN="$(fresh_copy "$CACHE/build/vsrobust" base_vsrobust)"
        else
          BIN="$(fresh_copy "$VSROBUST_BUILT" vsrobust)"
        fi
        run_sweep "$who, $threads thread(s), round $r" "$threads" "$TRIALS"
        WALLS[$who.$threads]+="$WALL "
        CPUS[$who.$threads]+="$CPU "
      done
    done
  done
  unset BIN

  echo
  echo "## Sweep timing against ${SHA:0:12}: $(basename "$EXPERIMENT"), $TRIALS trials, $ROUNDS interleaved rounds"
  echo
  echo "Host: $(nproc) CPUs; load average at end: $(cut -d' ' -f1-3 /proc/loadavg)."
  echo "This: $BUILD_DIR/vsrobust, a fresh copy each round ($(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- src include || echo ', with uncommitted changes'))."
  echo "Base: $CACHE/build/vsrobust, a fresh copy each round."
  echo
  speedup_table base this

  if [[ -n "$COUNT" ]]; then
    command -v valgrind >/dev/null || "$ROOT/scripts/setup.sh" valgrind
    declare -A IR
    for who in base this; do
      if [[ $who == base ]]; then B="$BASE_BIN"; else B="$VSROBUST"; fi
      echo "== $who: instructions of $COUNT trials (callgrind)" >&2
      valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.$who" "$B" run "$EXPERIMENT" \
        -o "$TMP/x.h5" --force --quiet --threads 1 --trials "$COUNT" >/dev/null 2>"$TMP/cg.err" ||
        { echo "bench_sweep.sh: callgrind of the $who build failed:" >&2; cat "$TMP/cg.err" >&2; exit 1; }
      IR[$who]=$(awk '/^summary:/ { print $2 }' "$TMP/cg.$who")
    done
    echo
    echo "## Instructions of a $COUNT-trial sweep on 1 thread (callgrind)"
    echo
    echo "| base | this | this / base |"
    echo "|---:|---:|---:|"
    echo "| ${IR[base]} | ${IR[this]} | $(awk -v a="${IR[this]}" -v b="${IR[base]}" 'BEGIN { printf "%.4f", a / b }') |"
  fi

  if [[ -x "$BASE_BENCH" && -x "$THIS_BENCH" ]]; then
    # The benchmarks both builds have, minimum CPU time over the rounds (each round runs base
    # then this, so a burst of load hits both alike).
    list() { "$1" --benchmark_list_tests 2>/dev/null | sort -u; }
    COMMON=$(comm -12 <(list "$BASE_BENCH") <(list "$THIS_BENCH") | grep -E '^BM_(Step|Homography|Measure|Estimate|Project|Pose|Se3|Quaternion|Rank|Stage|PaperRun)' || true)
    if [[ -n "$COMMON" ]]; then
      FILTER="^($(paste -sd'|' <<<"$COMMON" | sed 's/[][()]/\\&/g'))\$"
      # This build's whole step in lanes (BM_LanesStep*, K trials an iteration), in the same
      # rounds: its CPU time per trial-step (1 / items a second) against the base's BM_StepImage.
      LANES=$(list "$THIS_BENCH" | grep -E '^BM_LanesStep' || true)
      declare -A NS
      for ((r = 1; r <= ROUNDS; ++r)); do
        for who in base this lanes; do
          if [[ $who == base ]]; then B="$BASE_BENCH"; else B="$THIS_BENCH"; fi
          F="$FILTER"
          if [[ $who == lanes ]]; then
            [[ -n "$LANES" ]] || continue
            F="^($(paste -sd'|' <<<"$LANES" | sed 's/[][()]/\\&/g'))\$"
          fi
          echo "== $who benchmarks, round $r" >&2
          # (JSON, not CSV: the CSV reporter drops runs whose counters differ from the first's.)
          while read -r name t; do NS[$who.$name]+="$t "; done < <(
            "$B" --benchmark_filter="$F" --benchmark_min_time=0.1 --benchmark_format=json 2>/dev/null |
              python3 -c 'import json, sys
scale = {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}
per_item = sys.argv[1] == "lanes"
for b in json.load(sys.stdin)["benchmarks"]:
    print(b["name"], 1e9 / b["items_per_second"] if per_item else b["cpu_time"] * scale[b["time_unit"]])' "$who")
        done
      done
      echo
      echo "## Benchmarks against ${SHA:0:12} (CPU time per iteration, minimum of $ROUNDS interleaved rounds)"
      echo
      echo "| benchmark | base ns | this ns | this / base |"
      echo "|---|---:|---:|---:|"
      while read -r name; do
        b=$(fastest <<<"${NS[base.$name]:-}")
        t=$(fastest <<<"${NS[this.$name]:-}")
        if [[ -n "$b" && -n "$t" ]]; then
          echo "| $name | $(printf '%.0f' "$b") | $(printf '%.0f' "$t") | $(ratio "$t" "$b") |"
        fi
      done <<<"$COMMON"
      b=$(fastest <<<"${NS[base.BM_StepImage]:-}")
      if [[ -n "$LANES" && -n "$b" ]]; then
        echo
        echo "## The whole step in lanes: CPU time per trial-step against the base's BM_StepImage (minimum of $ROUNDS rounds)"
        echo
        echo "| benchmark | this ns per trial-step | base BM_StepImage ns | this / base |"
        echo "|---|---:|---:|---:|"
        while read -r name; do
          t=$(fastest <<<"${NS[lanes.$name]:-}")
          if [[ -n "$t" ]]; then
            echo "| $name | $(printf '%.0f' "$t") | $(printf '%.0f' "$b") | $(ratio "$t" "$b") |"
          fi
        done <<<"$LANES"
      fi
    fi
  fi
  exit 0
fi

# --- --lanes: this build, the SIMD lanes off against on, interleaved ------------------------
if [[ $LANES_AB -eq 1 ]]; then
  declare -A WALLS CPUS
  for threads in 1 2; do
    for ((r = 1; r <= ROUNDS; ++r)); do
      if ((r % 2)); then order="off on"; else order="on off"; fi
      for lanes in $order; do
        env=off
        [[ $lanes == on ]] && env=auto
        VSROBUST="$(fresh_copy "$VSROBUST_BUILT" vsrobust)"
        VSROBUST_LANES=$env run_sweep "lanes $lanes, $threads thread(s), round $r" "$threads" "$TRIALS"
        WALLS[$lanes.$threads]+="$WALL "
        CPUS[$lanes.$threads]+="$CPU "
      done
    done
  done
  echo
  echo "## The SIMD lanes off against on: $(basename "$EXPERIMENT"), $TRIALS trials, $ROUNDS interleaved rounds"
  echo
  echo "Host: $(nproc) CPUs; load average at end: $(cut -d' ' -f1-3 /proc/loadavg)."
  echo "This: $BUILD_DIR/vsrobust, a fresh copy each round ($(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet HEAD -- src include || echo ', with uncommitted changes'))."
  echo
  speedup_table off on
  exit 0
fi

ROWS=()
row() {  # label threads trials t_max
  ROWS+=("| $1 | $2 | $3 | $4 | $WALL | $CPU | $(cores "$CPU" "$WALL") | $(rate "$3" "$WALL") | $(mib "$RSS_KB") |")
}

TMAX_EXP=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["simulation"]["t_max"])' "$EXPERIMENT" 2>/dev/null || echo "experiment")

run_sweep "timing, 1 thread" 1 "$TRIALS"
W1=$WALL; row "timing" 1 "$TRIALS" "$TMAX_EXP"
run_sweep "timing, 2 threads" 2 "$TRIALS"
W2=$WALL; C2=$CPU; row "timing" 2 "$TRIALS" "$TMAX_EXP"
for n in "${RSS_TRIALS[@]}"; do
  run_sweep "peak RSS, $n trials" "$RSS_THREADS" "$n" --set "simulation.t_max=$RSS_TMAX"
  row "RSS" "$RSS_THREADS" "$n" "$RSS_TMAX"
done

R1=$(rate "$TRIALS" "$W1")
R2=$(rate "$TRIALS" "$W2")
SPEEDUP=$(awk -v a="$W1" -v b="$W2" 'BEGIN { printf "%.2f", (b > 0 ? a / b : 0) }')

echo
echo "## vsrobust sweep timing: $(basename "$EXPERIMENT")"
echo
echo "Host: $(nproc) CPUs, $(uname -m); load average at end: $(cut -d' ' -f1-3 /proc/loadavg)."
echo "Binary: $VSROBUST"
echo
echo "- 1 thread:  $R1 trials/s ($TRIALS trials in $W1 s)"
echo "- 2 threads: $R2 trials/s ($TRIALS trials in $W2 s)"
echo "- 2-thread speed-up: ${SPEEDUP}x"
if [[ "$C2" != "n/a" ]]; then
  USED2=$(cores "$C2" "$W2")
  if awk -v u="$USED2" 'BEGIN { exit !(u < 1.5) }'; then
    echo "- WARNING: the 2-thread run got only $USED2 cores on average (cpu/wall): other load on the"
    echo "  host limited it, so the speed-up above measures the host, not the program."
  fi
fi
echo "- RSS runs use --set simulation.t_max=$RSS_TMAX and --threads $RSS_THREADS: peak RSS does not depend"
echo "  on t_max (only the run time does; the exception is simulate()'s per-thread ln V buffer,"
echo "  8 bytes per step, 0.3 MB per thread at t_max = 40 s), so a short t_max keeps the"
echo "  100 000-trial run short."
echo
echo "| run | threads | trials | t_max (s) | wall (s) | cpu (s) | cores used | trials/s | peak RSS (MiB) |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
printf '%s\n' "${ROWS[@]}"
