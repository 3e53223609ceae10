#!/usr/bin/env bash
# SIGINT and SIGTERM to scripts/mpirun_sweep.sh (docs/mpi.md, "Interrupting"): the sweep under
# `mpirun -np 2` stops at a block boundary with exit 130, the committed rows kept (`check`
# sound, resumable), and no rank left running. Exit 77 (skipped, the reason said) without
# mpirun, without an MPI runner in the build, or as root without VSROBUST_PRIVILEGED_TESTS=1
# (mpirun needs --allow-run-as-root there).
#
# The script is started with SIGINT at its default, as at a terminal. A job that a script puts
# in the background starts with SIGINT ignored, and a shell cannot undo that (mpirun_sweep.sh
# then says so on stderr, checked last). And the pid signalled must be the script's own: a
# shell function run with `&` is a subshell whose child is the script, and the signal would go
# to that subshell (SIGINT ignored: the sweep ran to the end and exited 0; SIGTERM killed the
# subshell alone: exit 143, the sweep still running). `exec` makes the subshell the script.
#   mpi_interrupt_test.sh SOURCE_DIR      (VSROBUST, PYTHON in the environment)
set -u
SRC="$1"
V="${VSROBUST:?}"
PY="${PYTHON:-python3}"
MPIRUN_OPTS=(--oversubscribe)
if ! command -v mpirun >/dev/null; then echo "mpi_interrupt: skipped (no mpirun)"; exit 77; fi
if ! "$V" --version | grep -q "MPI runner: yes"; then echo "mpi_interrupt: skipped (no MPI runner in this build)"; exit 77; fi
if [ "$(id -u)" -eq 0 ]; then
  if [ "${VSROBUST_PRIVILEGED_TESTS:-0}" != 1 ]; then
    echo "mpi_interrupt: skipped (as root mpirun needs --allow-run-as-root: set VSROBUST_PRIVILEGED_TESTS=1)"
    exit 77
  fi
  MPIRUN_OPTS+=(--allow-run-as-root)
fi
T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
# 0.02 s trials of 20 steps: blocks of 256 commit every few tens of milliseconds per rank.
cat > "$T/fast.json" <<'JSON'
{"name":"fast","trials":400000,"seed":5,"sampler":"random",
 "calibration":{"alpha_scale":{"dist":"loguniform","min":0.5,"max":2}},
 "gains":{"k_v1":{"dist":"loguniform","min":1,"max":100}},
 "simulation":{"t_max":0.02,"dt":0.001}}
JSON
# The command, with SIGINT at its default (the pid of this subshell becomes the script's).
dfl() {
  exec "$PY" -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])' "$@"
}
# interrupt SIG [dfl]: the sweep under the script, SIG once its first block is committed.
interrupt() {
  local sig="$1" how="${2:-}" out="$T/$1${2:-}.h5"
  ${how:+dfl} "$SRC/scripts/mpirun_sweep.sh" "${MPIRUN_OPTS[@]}" -np 2 "$V" run "$T/fast.json" -o "$out" \
    --threads 1 --block 256 --quiet >"$T/$sig$how.out" 2>&1 &
  local pid=$! rc
  for _ in $(seq 400); do [ -e "$out" ] && break; sleep 0.025; done  # OUT.h5: a block committed
  [ -e "$out" ] || bad "SIG$sig: no block committed in 10 s: $(tail -3 "$T/$sig$how.out")"
  ps -o args= -p "$pid" | grep -q "^bash .*mpirun_sweep.sh" ||
    bad "SIG$sig: pid $pid is not the script: $(ps -o args= -p "$pid")"
  kill -"$sig" "$pid"
  wait "$pid"
  rc=$?
  [ "$rc" -eq 130 ] && grep -q -- "--resume" "$T/$sig$how.out" && ok ||
    bad "SIG$sig to mpirun_sweep.sh: exit $rc (want 130): $(grep -v bounds "$T/$sig$how.out" | head -5)"
  # Nothing left running: no process still has the file open for writing (check says when).
  local chk
  chk="$("$V" check "$out" 2>&1)"
  [ $? -eq 0 ] && grep -q "resumable: yes" <<<"$chk" && ! grep -q "in progress" <<<"$chk" && ok ||
    bad "SIG$sig: check: $chk"
  "$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1],'r'); n=int(f.attrs['rows_committed']); assert f.attrs['complete']==0 and 0 < n < 400000 and n % 256 == 0, n" "$out" &&
    ok || bad "SIG$sig: the committed rows are not whole blocks of an unfinished sweep"
}
interrupt INT dfl
interrupt TERM dfl
# Started with SIGINT ignored (a background job of this script, no dfl): the script says that
# SIGINT cannot stop it, and SIGTERM does.
interrupt TERM
grep -qF "mpirun_sweep.sh: SIGINT was ignored when this script started" "$T/TERM.out" && ok ||
  bad "no warning that SIGINT was ignored: $(head -3 "$T/TERM.out")"
! grep -qF "SIGINT was ignored" "$T/TERMdfl.out" && ok || bad "a warning with SIGINT at its default"
echo "mpi_interrupt: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
