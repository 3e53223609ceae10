#!/usr/bin/env bash
# mpirun for a sweep that keeps the exit code of an interrupted sweep (130, docs/mpi.md,
# "Interrupting"). OpenMPI's mpirun answers SIGINT and SIGTERM itself: it sends SIGTERM to the
# ranks (the sweep commits what it has) and exits 1 whatever they return. It forwards SIGUSR1 to
# every rank, on every node, and then exits with the first non-zero exit of a rank. So this
# script runs mpirun in a session of its own (a Ctrl-C at the terminal reaches this script, not
# mpirun) and turns SIGINT and SIGTERM into SIGUSR1 to mpirun.
# A process started with SIGINT ignored (a background job of a script, nohup) cannot trap it: a
# shell keeps a signal ignored at its entry ignored. The script then says so, and SIGTERM still
# stops the sweep (ctest mpi_interrupt).
# Usage: scripts/mpirun_sweep.sh [mpirun options] vsrobust run EXPERIMENT -o OUT.h5 [options]
set -u
setsid mpirun "$@" &
pid=$!
trap 'kill -USR1 "$pid" 2>/dev/null' INT TERM
[ "$(trap -p INT)" = "trap -- 'kill -USR1 \"\$pid\" 2>/dev/null' SIGINT" ] ||
  echo "mpirun_sweep.sh: SIGINT was ignored when this script started (a background job of a" \
    "script?): it cannot stop the sweep; SIGTERM does (kill -TERM $$)" >&2
while :; do
  wait "$pid"
  rc=$?
  kill -0 "$pid" 2>/dev/null || break # (a trapped signal ends `wait` early: wait again)
done
exit "$rc"
