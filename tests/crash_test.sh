#!/usr/bin/env bash
# The kill-in-the-window test (issue 28, docs/results.md "Crash consistency"): a sweep is killed
# at many points of its I/O across the window where the chunk index of the old layout
# restructured (a v1 B-tree root of 64 chunks splits when the 65th is added: trial 64 with
# --block 1), and at random points; after every kill, `vsrobust check` must find the file
# sound (every committed row read and its checksum verified), `run --resume` must complete
# it, and the completed /trials must be bitwise identical to an uninterrupted run's.
#   SIGKILL  at the Nth pwrite of the writer (an LD_PRELOAD shim, tests/crash/kill_at_write.c):
#            every STRIDE-th write across the window, and random writes over the whole run;
#   EFBIG    the file size limit (ulimit -f) set at sizes across the window (the program
#            ignores SIGXFSZ: exit 1 with the message);
#   ENOSPC   a small tmpfs, only with VSROBUST_PRIVILEGED_TESTS=1 (it mounts: root).
# And: SIGKILL while a resume continues a partial block; a torn write (cut at a page boundary,
# bounded: what it may damage is checked); EFBIG inside block 64 of the default blocks of 1024.
# Usage: VSROBUST=path/to/vsrobust PYTHON=python3 KILL_SHIM=path/to/kill_at_write.so \
#        crash_test.sh SOURCE_DIR
set -u
SRC="$1"
V="${VSROBUST:?}"
PY="${PYTHON:-python3}"
SHIM="${KILL_SHIM:?}"
PRIVILEGED="${VSROBUST_PRIVILEGED_TESTS:-0}"
# On a tmpfs where there is one (/dev/shm): a kill leaves the page cache behind, so the test
# needs no disk, and each commit's fsync (docs/results.md, "Durability"; ~10 ms on a disk, 80
# commits a sweep here) would otherwise take most of its time.
if [ -d /dev/shm ] && [ -w /dev/shm ]; then T="$(mktemp -d -p /dev/shm)"; else T="$(mktemp -d)"; fi
trap 'mountpoint -q "$T/small" 2>/dev/null && umount "$T/small"; rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }

# 80 trials of 0.02 s, one block (one chunk) per trial, every trajectory recorded (so that
# /trajectories grows across the window too).
EXP="$T/fast.json"
cat > "$EXP" <<JSON
{"name":"crash","trials":80,"seed":5,"sampler":"random",
 "calibration":{"alpha_scale":{"dist":"loguniform","min":0.5,"max":2}},
 "gains":{"k_v1":{"dist":"loguniform","min":1,"max":100}},
 "simulation":{"t_max":0.02,"dt":0.001},"record":{"trajectories":${CRASH_TRAJECTORIES:-80},"every":1}}
JSON
ARGS=(--block 1 --threads 1 --quiet)
run() { "$V" run "$EXP" "${ARGS[@]}" "$@" 2>/dev/null; }
# The number of writes of a sweep of N trials (the writes before its block N end there).
writes() {
  rm -f "$T/count.h5"
  VSROBUST_COUNT_WRITES="$T/count" LD_PRELOAD="$SHIM" run --trials "$1" -o "$T/count.h5"
  cat "$T/count"
}

run -o "$T/full.h5" || bad "uninterrupted run"
# No chunk holding committed values is rewritten by a later commit: /trials_hash has one chunk
# per block, as the columns have (its chunks of 256 blocks were rewritten at every commit, and
# a kill that cut such a write left the committed hashes unreadable: Fletcher32).
"$PY" -c "import h5py; f = h5py.File('$T/full.h5', 'r'); d = f['trials_hash']; assert d.chunks == (1, d.shape[1]), d.chunks; assert all(f['trials'][c].chunks == (1,) for c in f['trials']), 'column chunks'" \
  && ok || bad "a chunk of /trials_hash or of a column spans more than one block"
# A fault inside HDF5 while a reader reads (the shim raises the signal in HDF5's first pread,
# as damage can make HDF5 1.10 fault): the readers read in a child (src/results/results_contained.hpp),
# so the command reports the damaged file by name and exits 2, for every reading subcommand.
for sig in FPE SEGV BUS; do
  num=$(kill -l "$sig")
  for cmd in check summarize export; do
    out="$(VSROBUST_FAULT_AT_READ="$num" LD_PRELOAD="$SHIM" "$V" $cmd "$T/full.h5" 2>&1 >/dev/null)"; rc=$?
    [ "$rc" -eq 2 ] && [ "$out" = "vsrobust: error: $T/full.h5: the file is damaged: the HDF5 library faulted reading it (SIG$sig)" ] \
      && ok || bad "$cmd with SIG$sig inside HDF5: exit $rc: $out"
  done
done
out="$(VSROBUST_FAULT_AT_READ="$(kill -l FPE)" LD_PRELOAD="$SHIM" "$V" compare "$T/full.h5" "$T/full.h5" 2>&1 >/dev/null)"; rc=$?
[ "$rc" -eq 2 ] && [ "$out" = "vsrobust: error: $T/full.h5: the file is damaged: the HDF5 library faulted reading it (SIGFPE)" ] \
  && ok || bad "compare with SIGFPE inside HDF5: exit $rc: $out"
total=$(writes 80)
first=$(writes 60)
last=$(writes 70)
echo "crash: $total writes in the sweep; the window (trials 60..70) is writes $first..$last"

# After a writer died: check, resume, keep the completed file for the comparison at the end.
# A writer that died before its first commit leaves no OUT.h5 (only OUT.h5.tmp): a new run
# must then complete.
n=0
recover() {
  local what="$1" f="$2"
  n=$((n + 1))
  if [ ! -e "$f" ]; then
    run -o "$f" || { bad "$what: a new run after a writer died before its first commit"; return; }
  else
    local out
    out="$("$V" check "$f" 2>&1)"
    if [ $? -ne 0 ] || ! grep -q ": sound," <<<"$out"; then bad "$what: check: $out"; return; fi
    run -o "$f" --resume || { bad "$what: --resume failed: $("$V" run "$EXP" "${ARGS[@]}" -o "$f" --resume 2>&1 | tail -1)"; return; }
  fi
  mv "$f" "$T/done_$n.h5" && ok
}

# identical REF FILE...: every FILE complete, with /trials bitwise REF's (column digests as
# tests/regression/digests.py computes them) and the same trajectories.
identical() {
  "$PY" - "$SRC" "$@" <<'PYEOF'
import sys, h5py, numpy as np
sys.path.insert(0, sys.argv[1] + "/tests/regression")
from digests import column_digests
ref = column_digests(sys.argv[2])
with h5py.File(sys.argv[2], "r") as f:
    rows = int(f.attrs["rows_committed"])
    traj = {k: {d: f["trajectories"][k][d][()].tobytes() for d in f["trajectories"][k]} for k in f["trajectories"]}
bad = 0
for p in sys.argv[3:]:
    with h5py.File(p, "r") as f:
        if f.attrs["complete"] != 1 or int(f.attrs["rows_committed"]) != rows:
            print(p, "not complete"); bad += 1; continue
        got = {k: {d: f["trajectories"][k][d][()].tobytes() for d in f["trajectories"][k]} for k in f["trajectories"]}
    moved = [c for c, h in column_digests(p).items() if ref.get(c) != h]
    if moved or set(ref) != set(column_digests(p)) or got != traj:
        print(p, "differs:", moved[:5], "trajectories differ" if got != traj else ""); bad += 1
print(f"crash: {len(sys.argv) - 3} recovered files identical to the uninterrupted run" if not bad else f"crash: {bad} differ")
sys.exit(1 if bad else 0)
PYEOF
}

# SIGKILL at every STRIDE-th write across the window (a stride prime to the writes of a block,
# so that the kills fall at every phase of a block: chunk writes, index nodes, object headers,
# flush, commit marker) and at random writes over the whole sweep. CRASH_TORN=1 makes each kill
# cut its write at a page boundary instead (docs/results.md: what that can still damage).
# (523: 9 kills in the window, in 9 phases of a block; CRASH_STRIDE=241 for 18, as before: the
# SIGKILL loop was 56% of the test's time, docs/ci.md.)
STRIDE=${CRASH_STRIDE:-523}
TORN=${CRASH_TORN:-0}
RANDOM=28
points=()
for ((k = first; k <= last; k += STRIDE)); do points+=("$k"); done
for i in 1 2 3 4; do points+=($((1 + (RANDOM * 32768 + RANDOM) % total))); done
for k in "${points[@]}"; do
  f="$T/k.h5"
  rm -f "$f" "$f.tmp" "$f.lock"
  { VSROBUST_KILL_AT_WRITE=$k VSROBUST_KILL_TORN=$TORN LD_PRELOAD="$SHIM" run -o "$f"; } 2>/dev/null
  rc=$?
  [ "$rc" -eq 137 ] || { bad "SIGKILL at write $k: exit $rc, want 137"; continue; }
  recover "SIGKILL at write $k" "$f"
done

# Torn writes, bounded: a kill that cuts a write at a page boundary (the kernel copies a long
# write page by page, and SIGKILL can stop it between two pages), at CRASH_TORN_KILLS writes
# that span a page boundary, spread across the window; /trials only (no trajectories: a cut
# write of /trajectories' symbol-table node, whose entries are sorted by name, can lose
# committed trajectories; docs/results.md). What such a kill may do: a cut rewrite of a
# column's index node (its header counts the new entry, the rest of the node is old) hides the
# chunk of the last committed block. So after each kill, `check` either finds the file sound
# (and --resume completes it, identical to an uninterrupted run) or refuses it naming rows of
# the last committed block only, every row before that block reading back as written.
TEXP="$T/torn.json"
sed -e "s/\"trajectories\":${CRASH_TRAJECTORIES:-80}/\"trajectories\":0/" "$EXP" > "$TEXP"
trun() { "$V" run "$TEXP" "${ARGS[@]}" "$@" 2>/dev/null; }
trun -o "$T/tfull.h5" || bad "uninterrupted run (torn writes)"
# (The writes that span a page, counted in the whole sweep: a shorter one, --trials 60, has a
# smaller index node, so fewer of them. The window is then trials 60..70 in proportion.)
rm -f "$T/count.h5"
VSROBUST_COUNT_TORN="$T/count" LD_PRELOAD="$SHIM" trun -o "$T/count.h5"
tfirst=$(($(cat "$T/count") * 60 / 80))
tlast=$(($(cat "$T/count") * 70 / 80))
tkills=${CRASH_TORN_KILLS:-6}
tdone=() tsound=0 tconfined=0
for ((i = 0; i < tkills; ++i)); do
  k=$((tfirst + i * (tlast - tfirst) / tkills))
  f="$T/t$i.h5"
  rm -f "$f" "$f.tmp" "$f.lock"
  { VSROBUST_KILL_AT_TORN=$k LD_PRELOAD="$SHIM" trun -o "$f"; } 2>/dev/null
  rc=$?
  [ "$rc" -eq 137 ] || { bad "torn write $k: exit $rc, want 137"; continue; }
  out="$("$V" check "$f" 2>&1)"
  rc=$?
  if [ "$rc" -eq 0 ]; then
    trun -o "$f" --resume && tdone+=("$f") && tsound=$((tsound + 1)) && ok || bad "torn write $k: --resume failed"
  elif [ "$rc" -eq 2 ] && "$PY" - "$T/tfull.h5" "$f" "$out" <<'PYEOF'; then
import re, sys, h5py
ref, f = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r", locking=False)
n = int(f.attrs["rows_committed"])
m = re.search(r": /trials/\w+ rows (\d+)\.\.(\d+): ", sys.argv[3])
assert m and int(m.group(1)) == int(m.group(2)) == n - 1, ("not the last committed block", n, sys.argv[3])
for c in ref["trials"]:
    assert f["trials"][c][: n - 1].tobytes() == ref["trials"][c][: n - 1].tobytes(), c
PYEOF
    tconfined=$((tconfined + 1))
    ok
  else
    bad "torn write $k: check exit $rc, the damage not confined to the last committed block: $out"
  fi
done
[ "${#tdone[@]}" -gt 0 ] && { identical "$T/tfull.h5" "${tdone[@]}" || bad "torn writes: a recovered file differs"; }
echo "crash: $tkills torn writes (of $tfirst..$tlast spanning a page): $tsound sound and resumed, $tconfined refused with the damage confined to the last committed block"

# A resume after a partial block (a sweep stopped inside a block: a second Ctrl-C, or a kill with
# another --block): here 5 rows committed in blocks of 1, resumed in blocks of 8. The resume
# never writes a chunk twice once it holds committed rows: it carries the 5 rows to its first
# block and puts its file in place only once that whole block is committed. So a kill at any
# write of the resume leaves at OUT.h5 either the old file, bitwise, or a file committed to a
# multiple of 8 rows; before, the resume put its copy (5 rows) in place and then rewrote that
# chunk to add rows 5..7 (kills at writes 743..1061, every 53rd from 1 to 1591, left that copy in place).
rm -f "$T/p0.h5"
{ VSROBUST_KILL_AT_WRITE=$(($(writes 5) + 10)) LD_PRELOAD="$SHIM" run -o "$T/p0.h5"; } 2>/dev/null
"$PY" -c "import h5py,sys; assert int(h5py.File(sys.argv[1],'r').attrs['rows_committed']) == 5" "$T/p0.h5" ||
  bad "partial block: the killed sweep did not leave 5 rows committed"
rm -f "$T/p0.h5.lock" "$T/p0.h5.tmp"
sum0="$(md5sum < "$T/p0.h5")"
for ((k = 1; k <= 1100; k += 137)); do
  f="$T/p.h5"
  rm -f "$f.tmp" "$f.lock"
  cp "$T/p0.h5" "$f"
  { VSROBUST_KILL_AT_WRITE=$k VSROBUST_KILL_TORN=$TORN LD_PRELOAD="$SHIM" "$V" run "$EXP" --block 8 --threads 1 --quiet -o "$f" --resume; } 2>/dev/null
  [ "$(md5sum < "$f")" = "$sum0" ] ||
    "$PY" -c "import h5py,sys; n = int(h5py.File(sys.argv[1],'r').attrs['rows_committed']); sys.exit(n % 8 != 0)" "$f" ||
    { bad "a resume after a partial block, killed at write $k: OUT.h5 holds a partial block being rewritten"; continue; }
  recover "a resume after a partial block, SIGKILL at write $k" "$f"
done

# SIGXFSZ: the file size limit at sizes across the window (the sizes of sweeps of 60..70 trials).
size() { rm -f "$T/s.h5"; run --trials "$1" -o "$T/s.h5"; stat -c %s "$T/s.h5"; }
lo=$(($(size 60) / 1024))
hi=$(($(size 70) / 1024))
step=$(((hi - lo) / 6 + 1))
# (every other size, 3 of the 6 spaced by step; CRASH_SIZES=all for all 6. The test prints how many.)
xstep=$([ "${CRASH_SIZES:-}" = all ] && echo "$step" || echo $((2 * step)))
nx=0
for ((kb = lo; kb <= hi; kb += xstep)); do
  nx=$((nx + 1))
  f="$T/x.h5"
  rm -f "$f" "$f.tmp" "$f.lock"
  (ulimit -f "$kb"; exec "$V" run "$EXP" "${ARGS[@]}" -o "$f" 2>"$T/err")
  rc=$?
  # SIGXFSZ is ignored: the write fails with EFBIG and is reported as a write error.
  [ "$rc" -eq 1 ] && grep -qE "failed \(File too large\); (the [0-9]+ rows committed before are intact|nothing was committed)" "$T/err" || { bad "ulimit -f $kb: exit $rc (want 1): $(tail -1 "$T/err")"; continue; }
  recover "SIGXFSZ at $kb KiB" "$f"
done
echo "crash: $nx file size limits across the window ($lo..$hi KiB)"

# A write error before the first commit (ulimit -f 8: the file's first flush fails): exit 1 with
# the message, no crash at exit (it segfaulted, 139), no OUT.h5 (issue 28, 7).
rm -f "$T/early.h5" "$T/early.h5.tmp"
(ulimit -f 8; exec "$V" run "$EXP" "${ARGS[@]}" -o "$T/early.h5" 2>"$T/err")
rc=$?
[ "$rc" -eq 1 ] && grep -q "^vsrobust: error: $T/early.h5: .*failed (File too large)" "$T/err" && [ ! -e "$T/early.h5" ] && ok ||
  bad "ulimit -f 8: exit $rc (want 1), $(grep -v bounds "$T/err" | tail -1)"

# ENOSPC: a tmpfs of a size across the window; the sweep stops with exit 1, the file (copied
# out of the full filesystem) is checked and resumed.
if [ "$PRIVILEGED" != 1 ]; then
  echo "crash: full-disk cases skipped (they mount a tmpfs: set VSROBUST_PRIVILEGED_TESTS=1, as root)"
else
  mkdir -p "$T/small"
  for ((kb = lo + 4; kb <= hi + 4; kb += 2 * step)); do
    mount -t tmpfs -o size=${kb}k tmpfs "$T/small" 2>/dev/null || { echo "crash: cannot mount a tmpfs: full-disk cases skipped"; break; }
    "$V" run "$EXP" "${ARGS[@]}" -o "$T/small/x.h5" >/dev/null 2>&1
    rc=$?
    [ "$rc" -eq 1 ] || bad "ENOSPC at $kb KiB: exit $rc, want 1"
    rm -f "$T/e.h5"
    [ -e "$T/small/x.h5" ] && cp "$T/small/x.h5" "$T/e.h5"
    umount "$T/small"
    recover "ENOSPC at $kb KiB" "$T/e.h5"
  done
fi


# The window in the default blocks of 1024 (issue 28's reproduction: its index split at trials
# 65 536..66 559): a file size limit that falls inside block 64's writes. (The issue's own limit,
# 11 800 KiB, now falls at trials 58 368..59 391: the columns of formats 5 to 7 and the block
# hashes made a row ~20 bytes larger; docs/results.md.) The limit is set from the file itself:
# half-way through the bytes of block 64's chunks in the uninterrupted file (chunks are
# appended in order), so that it falls inside block 64 whatever a row takes. Light trials
# (2 steps): the writing is what is tested; 66 blocks, so that each column's index is the
# sized one of a sweep of more than 64 blocks.
WEXP="$T/window.json"
sed -e 's/"trials":80/"trials":67584/' -e 's/"t_max":0.02/"t_max":0.002/' \
  -e "s/\"trajectories\":${CRASH_TRAJECTORIES:-80}/\"trajectories\":3/" "$EXP" > "$WEXP"
wrun() { "$V" run "$WEXP" --threads 2 --quiet "$@" 2>/dev/null; }
wrun -o "$T/wfull.h5" || bad "uninterrupted run (blocks of 1024)"
kb=$("$PY" -c "
import h5py, sys
f = h5py.File(sys.argv[1], 'r')
chunks = [f['trials'][c].id.get_chunk_info_by_coord((65536,)) for c in f['trials']]
print((min(i.byte_offset for i in chunks) + max(i.byte_offset + i.size for i in chunks)) // 2 // 1024)" "$T/wfull.h5")
f="$T/w.h5"
(ulimit -f "$kb"; exec "$V" run "$WEXP" --threads 2 --quiet -o "$f" 2>"$T/err")
rc=$?
if ! grep -qF "writing trials 65536..66559 failed (File too large); the 65536 rows committed before are intact" "$T/err" || [ "$rc" -ne 1 ]; then
  bad "blocks of 1024, ulimit -f $kb: exit $rc (want 1, in block 64): $(grep -v bounds "$T/err" | tail -1)"
elif ! out="$("$V" check "$f" 2>&1)" || ! grep -q "rows committed: 65536 of 67584" <<<"$out"; then
  bad "blocks of 1024, ulimit -f $kb: check: $out"
elif ! wrun -o "$f" --resume; then
  bad "blocks of 1024, ulimit -f $kb: --resume failed"
else
  identical "$T/wfull.h5" "$f" && ok || bad "blocks of 1024: the recovered file differs from the uninterrupted run"
fi

# Every completed file: complete, and /trials bitwise identical to the uninterrupted run's,
# trajectories included.
identical "$T/full.h5" "$T"/done_*.h5 || bad "a recovered file differs from the uninterrupted run"
echo "crash: $n kills, $pass passed, $fail failed"
[ "$fail" -eq 0 ] && [ "$n" -gt 0 ]
