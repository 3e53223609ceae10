#!/usr/bin/env python3
"""How much code a sweep's step runs, from a callgrind profile: the hot code's bytes.

  valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file=cg.out \
      BUILD/vsrobust run experiments/order-of-magnitude.json -o /tmp/x.h5 --force --quiet \
      --threads 1 --trials 20
  /usr/bin/python3 tests/bench/hot_code.py cg.out BUILD/vsrobust [--min N] [--top T]

An instruction is hot if it ran at least N times (default 20 000: with the 88 541 lane steps of
that sweep's 20 trials, in at least a quarter of them). For the binary's own hot instructions
the script prints their bytes (each instruction's size from the objdump disassembly), the
64-byte cache lines they touch (what the L1 instruction cache must hold: 32 KB on this
host, `getconf LEVEL1_ICACHE_SIZE`), and both per function, the T largest (default 12).
docs/performance.md, "The four-point pair in the trials' own vectors".
"""
import argparse
import bisect
import collections
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from callgrind_stages import parse_callgrind  # noqa: E402
from instruction_mix import disassemble  # noqa: E402


def functions(binary):
    """Sorted (start, end, name) of the binary's functions (nm -C -S)."""
    out = subprocess.run(["nm", "-C", "-S", "--defined-only", binary], capture_output=True,
                         text=True, check=True).stdout
    fns = []
    for line in out.splitlines():
        m = re.match(r"^([0-9a-f]+) ([0-9a-f]+) [tTwW] (.*)$", line)
        if m:
            start = int(m.group(1), 16)
            fns.append((start, start + int(m.group(2), 16), m.group(3)))
    return sorted(fns)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("profile")
    ap.add_argument("binary")
    ap.add_argument("--min", type=int, default=20000, help="executions that make an instruction hot")
    ap.add_argument("--top", type=int, default=12)
    a = ap.parse_args()
    self_cost, _ = parse_callgrind(a.profile)
    ins = disassemble(a.binary)
    addrs = sorted(ins)
    size = {x: y - x for x, y in zip(addrs, addrs[1:])}
    name = os.path.basename(a.binary)
    hot = sorted(addr for (ob, addr), n in self_cost.items()
                 if n >= a.min and ob and os.path.basename(ob) == name and addr in size)
    fns = functions(a.binary)
    starts = [f[0] for f in fns]
    by_bytes, by_lines = collections.Counter(), collections.defaultdict(set)
    for addr in hot:
        i = bisect.bisect_right(starts, addr) - 1
        fn = fns[i][2] if i >= 0 and addr < fns[i][1] else "?"
        by_bytes[fn] += size[addr]
        by_lines[fn].add(addr >> 6)
    lines = set().union(*by_lines.values()) if by_lines else set()
    print(f"instructions run at least {a.min} times: {len(hot)}, {sum(by_bytes.values())} bytes, "
          f"{len(lines)} cache lines of 64 bytes ({len(lines) * 64 / 1024:.1f} KB)")
    print("| function | bytes | lines |\n|---|---:|---:|")
    for fn, b in by_bytes.most_common(a.top):
        print(f"| {fn[:90]} | {b} | {len(by_lines[fn])} |")


if __name__ == "__main__":
    main()
