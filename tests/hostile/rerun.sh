#!/usr/bin/env bash
# The adversarial round of issue 28, rerun: every case its list 1-8 names, one line each (case,
# expected, got). A case that is an automated test already is named with its test and not run
# here; the others run now, each in a few seconds (the whole script: about a minute; cases that
# need root, a tmpfs or mpirun say "skipped" and why without them).
#
#   tests/hostile/rerun.sh BUILD      (BUILD/vsrobust; /usr/bin/python3 with h5py)
#
# Outcomes: "as expected", "NOT as expected" (exit 1 at the end), "automated" (the test that
# runs it), "skipped" (why). The counts per outcome close the table.
set -uo pipefail
BUILD="$(cd "${1:?usage: rerun.sh BUILD}" && pwd)"
SRC="$(cd "$(dirname "$0")/../.." && pwd)"
V="$BUILD/vsrobust"
PY="${PYTHON:-/usr/bin/python3}"
T="$(mktemp -d /tmp/vsrobust-hostile.XXXXXX)"
trap 'umount "$T/mnt" 2>/dev/null; rm -rf "$T"' EXIT
declare -A count=()
row() {  # id, case, expected, outcome, got
  printf '%-4s| %-58s| %-44s| %-15s| %s\n' "$1" "$2" "$3" "$4" "$5"
  count[$4]=$(( ${count[$4]:-0} + 1 ))
}
judge() {  # id, case, expected, got, condition (0 = as expected)
  if [ "$5" -eq 0 ]; then row "$1" "$2" "$3" "as expected" "$4"; else row "$1" "$2" "$3" "NOT as expected" "$4"; fi
}
auto() { row "$1" "$2" "$3" automated "$4"; }
# The exit code and the first error line of a command, with stdout and stderr kept.
runc() { "$@" >"$T/out" 2>"$T/err"; echo $?; }
first_error() { { grep -m1 "vsrobust: error" "$T/err" || grep -m1 -v "/bounds" "$T/err"; } | cut -c1-140; }

printf '%-4s| %-58s| %-44s| %-15s| %s\n' case "what was tried" expected outcome got
FAST2='{"name":"fast2","trials":20000,"seed":5,"sampler":"random","calibration":{"alpha_scale":{"dist":"loguniform","min":0.5,"max":2}},"gains":{"k_v1":{"dist":"loguniform","min":1,"max":100}},"simulation":{"t_max":0.02,"dt":0.001},"record":{"trajectories":3,"every":1}}'
echo "$FAST2" > "$T/fast2.json"

# 1. A crash or a full disk in the index-growth window. The issue's limit, 11 800 KiB, fell in
# the window (trials 65 536..66 559) of its build; rows are larger since (the columns of formats
# 5 to 7 and the block hashes: ~204 bytes a row, against ~184), and it now falls at trials
# 58 368..59 391, before the window. So the limit is set from the file itself: the size of a
# 65 536-trial file plus half a block (1.1), and the issue's figure is kept as 1.1b.
"$V" run "$T/fast2.json" -o "$T/w64.h5" --trials 65536 --quiet 2>/dev/null
"$V" run "$T/fast2.json" -o "$T/w65.h5" --trials 66560 --quiet 2>/dev/null
kb=$(( ($(stat -c %s "$T/w64.h5") + $(stat -c %s "$T/w65.h5")) / 2 / 1024 ))
rm -f "$T/w64.h5" "$T/w65.h5"
for c in "1.1 $kb 65536" "1.1b 11800 58368"; do
  set -- $c
  rm -f "$T/u.h5"
  rc=$( (ulimit -f "$2"; runc "$V" run "$T/fast2.json" -o "$T/u.h5" --trials 70000 --quiet) )
  msg="$(first_error)"
  crc=$(runc "$V" check "$T/u.h5")
  rrc=$(runc "$V" run "$T/fast2.json" -o "$T/u.h5" --trials 70000 --quiet --resume)
  n=$("$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1],'r',locking=False); print(int(f.attrs['rows_committed']), int(f.attrs['complete']))" "$T/u.h5" 2>/dev/null)
  judge "$1" "fast2, 70 000 trials under ulimit -f $2; check; --resume" "exit 1, trials $3.. named; check 0; resume 0, 70000 rows" "exit $rc ($msg); check $crc; resume $rrc; rows, complete: $n" \
    $([ "$rc" = 1 ] && [[ "$msg" == *"writing trials $3..$(($3 + 1023)) failed (File too large)"* ]] && [ "$crc" = 0 ] && [ "$rrc" = 0 ] && [ "$n" = "70000 1" ]; echo $?)
done
if [ "$(id -u)" -eq 0 ] && mkdir -p "$T/mnt" && mount -t tmpfs -o size=8m tmpfs "$T/mnt" 2>/dev/null; then
  # (--max-disk above the tmpfs: past the bound before work, to the full disk itself)
  rc=$(runc "$V" run "$T/fast2.json" -o "$T/mnt/s.h5" --block 16 --quiet --max-disk 1GB)
  msg="$(first_error)"
  crc=$(runc "$V" check "$T/mnt/s.h5")
  judge 1.2 "fast2 on an 8 MiB tmpfs, --block 16 (full disk); check" "exit 1 with the message, no crash; check 0" "exit $rc ($msg); check $crc" \
    $([ "$rc" = 1 ] && [ "$crc" = 0 ]; echo $?)
  umount "$T/mnt"
else
  row 1.2 "fast2 on a small tmpfs, --block 16 (full disk)" "exit 1 with the message, no crash" skipped "cannot mount a tmpfs (root needed)"
fi
# kill -9 at random times, --block 1: every file left is sound and resumes to the full rows.
"$V" run "$T/fast2.json" -o "$T/ref.h5" --trials 400 --block 1 --quiet --force 2>/dev/null
"$V" export "$T/ref.h5" -o "$T/ref.csv" 2>/dev/null
damaged=0 runs=0
for i in $(seq 1 12); do
  rm -f "$T/k.h5" "$T/k.h5.tmp" "$T/k.h5.lock"
  "$V" run "$T/fast2.json" -o "$T/k.h5" --trials 400 --block 1 --quiet 2>/dev/null &
  pid=$!
  sleep "0.$(( RANDOM % 9 + 1 ))$(( RANDOM % 10 ))"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  [ -e "$T/k.h5" ] || continue
  runs=$((runs + 1))
  if ! "$V" check "$T/k.h5" >/dev/null 2>&1 || ! "$V" run "$T/fast2.json" -o "$T/k.h5" --trials 400 --block 1 --quiet --resume >/dev/null 2>&1 ||
     ! "$V" export "$T/k.h5" -o "$T/k.csv" 2>/dev/null || ! cmp -s "$T/ref.csv" "$T/k.csv"; then
    damaged=$((damaged + 1))
  fi
done
judge 1.3 "kill -9 at random times, --block 1 (12 kills)" "every file left sound, resumed = uninterrupted" "$damaged damaged of $runs files left" \
  $([ "$damaged" = 0 ] && [ "$runs" -gt 0 ]; echo $?)
auto 1.4 "SIGKILL at exact writes, ulimit -f, ENOSPC across the window" "check sound, --resume bitwise identical" "ctest crash_consistency (tests/crash_test.sh)"

# 2. Silent misreads.
auto 2.1 "a flipped bit in a float column's type description" "refused, the layout named" "results: no silent misread: a type's layout, links, ..."
auto 2.2 "a trajectory chunk overwritten with zeros" "refused by its hash" "results: a trajectory reads back as written, ... zeros is refused by its hash"
auto 2.3 "a column that is a link to another column" "refused" "results: no silent misread: ... (a column that is a soft link to another)"

# 3. Damaged attributes: random bit flips (no crash, no silent change, memory under 1 GB).
"$V" run "$SRC/tests/fuzz/seed_results.json" -o "$T/seed.h5" --block 4 --quiet 2>/dev/null
"$PY" "$SRC/tests/fuzz/bitflip.py" "$V" "$T/seed.h5" --flips 200 --seed 28 > "$T/flips.txt" 2>&1
frc=$?
judge 3.1 "200 random bit flips of a results file: check, export" "refused or identical; no crash, no silent change" "$(tr '\n' ' ' < "$T/flips.txt" | cut -c1-160)" "$frc"
judge 3.2 "the same flips under a 1 GB address-space limit" "no allocation above it (none aborts)" "bitflip.py exit $frc" "$frc"

# 4. Paths.
auto 4.1 "a symlink planted at OUT.h5.lock" "refused, target untouched" "ctest cli_end_to_end (Paths)"
auto 4.2 "a symlink planted at OUT.h5.tmp" "removed, target untouched" "ctest cli_end_to_end (Paths)"
auto 4.3 "-o a FIFO, with and without --force" "refused, the FIFO kept" "ctest cli_end_to_end (Paths)"
if [ "$(id -u)" -eq 0 ] && mknod "$T/null" c 1 3 2>/dev/null; then
  rc=$(runc "$V" run "$SRC/experiments/smoke.json" -o "$T/null" --trials 4 --quiet --force)
  judge 4.4 "-o a character device node (mknod c 1 3) --force" "exit 2, the node kept" "exit $rc: $(first_error); $(stat -c %F "$T/null")" \
    $([ "$rc" = 2 ] && [ -c "$T/null" ]; echo $?)
else
  row 4.4 "-o a character device node --force" "exit 2, the node kept" skipped "mknod needs root"
fi
auto 4.5 "-o a symbolic link, with and without --force" "refused, link and target kept" "ctest cli_end_to_end (Paths)"
auto 4.6 "export X.h5 -o X.h5 (also ../X.h5 and a hard link)" "refused, X.h5 unchanged" "ctest cli_end_to_end (Paths)"
auto 4.7 "run --junit X.h5 -o X.h5; summarize X.h5 --junit X.h5" "refused" "ctest cli_end_to_end (Paths)"

# 5. Allocation without bound.
echo '{"trials":1,"simulation":{"dt":1e-6,"t_max":1000,"stop_on_convergence":false},"record":{"trajectories":1,"every":1}}' > "$T/huge.json"
rc=$( (ulimit -v 3000000; runc "$V" run "$T/huge.json" -o "$T/huge.h5") )
left=$(ls "$T" | grep -c '^huge.h5')
judge 5.1 "600 GB of trajectory under ulimit -v 3 GB (no --max-memory)" "exit 2 with the figure; nothing left" "exit $rc: $(first_error | cut -c1-90); $left files" \
  $([ "$rc" = 2 ] && [ "$left" = 0 ]; echo $?)
rc=$(runc timeout 60 "$V" run "$SRC/experiments/smoke.json" -o "$T/many.h5" --quiet --set trials=100000 --set record.trajectories=100000 --set record.every=1)
judge 5.2 "10^5 recorded trajectories, every = 1 (run)" "the disk and memory said before work" "exit $rc: $(first_error | cut -c1-110)" \
  $([ "$rc" = 2 ] && grep -q "GB of disk" "$T/err" && [ ! -e "$T/many.h5" ]; echo $?)
auto 5.3 "--max-memory, --max-disk refusals and the half-way warning" "refused with the figure; warned" "bounds before work: the memory and disk ...; ctest cli_end_to_end"

# 6. Hostile input.
auto 6.1 "an experiment nested 70 000 levels" "exit 2: nested deeper than 64" "hostile JSON: nesting, ...; ctest cli_end_to_end"
auto 6.2 "a results file whose config is nested 29 000 levels (check)" "exit 2: nested deeper than 64" "results: a stored config nested deeper than the JSON limit is refused, not parsed"
auto 6.3 "--expect of 30 000 characters" "exit 2: longer than 1024" "ctest cli_end_to_end; test_expect.cpp"
auto 6.4 "Python run(cfg, o, block=0)" "ConfigError before any work" "python_module: test_run_checks_every_argument_before_any_work"
auto 6.5 "Python run(..., threads=10**6)" "ConfigError before any work" "python_module: test_run_checks_every_argument_before_any_work"
auto 6.6 "Python: a self-referential dict as the experiment" "ConfigError: nested deeper" "python_module: test_nested_values_are_bounded_like_json_text"
auto 6.7 "Python: a 10^5-deep list in the experiment" "ConfigError: nested deeper" "python_module: test_nested_values_are_bounded_like_json_text"

# 7. Exit codes and signals.
auto 7.1 "--set simulation.dt=1e400" "exit 2, the value named" "ctest cli_end_to_end; hostile --set values: ..."
auto 7.2 "SIGXFSZ (ulimit -f) during a sweep" "exit 1 with the message" "ctest crash_consistency"
auto 7.3 "Ctrl-C during a block" "block committed, exit 130, resume printed" "ctest cli_end_to_end (SIGINT)"
auto 7.4 "a second Ctrl-C" "stops after the trials in flight, exit 130" "ctest cli_end_to_end (second SIGINT)"
MPIRUN=(mpirun --oversubscribe)
[ "$(id -u)" -eq 0 ] && MPIRUN+=(--allow-run-as-root)
# Bare mpirun exits 1 on SIGTERM or SIGINT whatever the ranks return (OpenMPI's handler,
# docs/mpi.md "Interrupting"); scripts/mpirun_sweep.sh turns them into SIGUSR1, which it forwards.
# (A background job of a script starts with SIGINT ignored, which a shell cannot undo: dfl
# starts the command with SIGINT at its default, as at a terminal. Its `exec` makes the pid of
# the job the command's: without it the signal went to the subshell running dfl, which ignores
# SIGINT, so the sweep ran to its end, and which SIGTERM killed alone, the sweep running on.)
dfl() { exec "$PY" -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])' "$@"; }
if command -v mpirun >/dev/null && "$V" --version | grep -q "MPI runner: yes"; then
  id=5
  for how in mpirun mpirun_sweep.sh; do
    for sig in TERM INT; do
      rm -f "$T/mpi.h5"
      if [ "$how" = mpirun ]; then
        dfl "${MPIRUN[@]}" -np 2 "$V" run "$T/fast2.json" -o "$T/mpi.h5" --trials 400000 --threads 1 --quiet >"$T/mpi.out" 2>&1 &
        want=1 wanted="exit 1 (OpenMPI's), the rows kept (check 0)"
      else
        dfl "$SRC/scripts/mpirun_sweep.sh" "${MPIRUN[@]:1}" -np 2 "$V" run "$T/fast2.json" -o "$T/mpi.h5" --trials 400000 --threads 1 --quiet >"$T/mpi.out" 2>&1 &
        want=130 wanted="exit 130, the rows kept (check 0)"  # (also ctest mpi_interrupt)
      fi
      pid=$!
      sleep 3
      kill -"$sig" "$pid"
      wait "$pid"
      rc=$?
      crc=$(runc "$V" check "$T/mpi.h5")
      judge "7.$id" "SIG$sig to $how -np 2 during a sweep" "$wanted" "exit $rc; check $crc" \
        $([ "$rc" = "$want" ] && [ "$crc" = 0 ]; echo $?)
      id=$((id + 1))
    done
  done
else
  for c in "7.5 mpirun" "7.7 mpirun_sweep.sh"; do
    row "${c% *}" "SIGTERM, SIGINT to ${c#* } -np 2" "the rows kept" skipped "no mpirun or no MPI runner in this build"
  done
fi
auto 7.9 "a write error before the first commit (ulimit -f 8)" "exit 1 with the message, no crash at exit" "ctest crash_consistency"

# 8. Minor.
auto 8.1 "JUnit XML with a control character in the name" "well-formed XML" "ctest cli_end_to_end"
auto 8.2 "Python summarize() in the process running run()" "the committed rows" "python_module: test_summarize_in_the_process_running_run"
auto 8.3 "Python run(trials=0)" "ConfigError" "python_module: test_run_checks_every_argument_before_any_work"
auto 8.4 "Python simulate(trial=1.5)" "ConfigError: must be an integer" "python_module: test_integers_are_not_rounded_and_lists_not_split"
auto 8.5 "Python wilson_interval(11, 10)" "ConfigError" "python_module: test_integers_are_not_rounded_and_lists_not_split"
auto 8.6 "Python summarize(expect=\"str\")" "TypeError" "python_module: test_integers_are_not_rounded_and_lists_not_split"

total=0
for k in "as expected" "NOT as expected" automated skipped; do
  printf '%s: %d\n' "$k" "${count[$k]:-0}"
  total=$((total + ${count[$k]:-0}))
done
echo "cases: $total"
[ "${count[NOT as expected]:-0}" -eq 0 ]
