#!/usr/bin/env python3
"""The mix of instructions a closed-loop step executes, from a callgrind profile.

  valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file=cg.out \
      BUILD/tests/bench/vsrobust_profile
  /usr/bin/python3 tests/bench/instruction_mix.py cg.out BUILD/tests/bench/vsrobust_profile [--steps N]

Every executed instruction of the profiled binary (callgrind's self cost per address, the
binary's own code: libm's calls are one class of their own) is classified from its objdump
disassembly (AT&T syntax: the destination is the last operand) into the resources it needs
on the processor: a load (a memory source operand), a store (a memory destination, push),
floating-point arithmetic (scalar or two-lane SSE2), shuffles and register moves of vector
registers, divisions and square roots, branches, and the rest (integer and address
arithmetic). An instruction can be a load and an arithmetic one (addsd 8(%rax),%xmm0): the
classes of the second table overlap; the first table puts each instruction in one class. The
third splits the floating-point arithmetic and the divisions and square roots into scalar (sd)
and two-lane (pd) instructions: how much of the step already fills SSE2's two lanes.
Per step = count / steps (20 001 observe() calls in vsrobust_profile's one paper-1 run).
The fourth counts element operations (docs/performance.md, "The step against the core's
peak"): each arithmetic instruction times its lanes (sd 1, pd on xmm 2, on ymm 4), split into
the flops (add, sub, mul; an FMA two), divisions, square roots and the other floating-point
operations (comparisons, logic, min, max, conversions, rounding).

The lane step, one trial-step = one lane of one call of step_lanes4_avx2:

  valgrind --tool=callgrind --dump-instr=yes --collect-atstart=no \
      --toggle-collect='step_lanes4_avx2*' --callgrind-out-file=cg.out \
      BUILD/tests/bench/vsrobust_bench --benchmark_filter='BM_LanesStepAvx2/4$' \
      --benchmark_min_time=0.2
  /usr/bin/python3 tests/bench/instruction_mix.py cg.out BUILD/tests/bench/vsrobust_bench \
      --steps 4*CALLS   (callgrind counts every run Google Benchmark makes while it picks the
                          iteration count, 1 + 10 + 100 + ... + the printed iterations: take the
                          calls of the toggled function from the profile, times its 4 lanes)
"""
import collections
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from callgrind_stages import parse_callgrind  # noqa: E402

FP_ARITH = re.compile(
    r"^v?(add|sub|mul|min|max|and|andn|or|xor|cmp[a-z]*|ucomi|comi|cvt[a-z0-9]*|round)(sd|pd|ss|ps)$")
DIVSQRT = re.compile(r"^v?(div|sqrt)(sd|pd|ss|ps)$")
SHUFFLE = re.compile(r"^v?(unpck[lh]pd|unpck[lh]ps|shufpd|shufps|movhlps|movlhps|movddup|pshufd|"
                     r"blendpd|blendvpd|movhpd|movlpd|movhps|movlps|pinsrq|pextrq|punpck[a-z]+)$")
VMOVE = re.compile(r"^v?(movapd|movaps|movupd|movups|movsd|movq|movdqa|movdqu|movd)$")


def disassemble(binary):
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-M", "att", binary],
                         capture_output=True, text=True, check=True).stdout
    ins = {}
    for line in out.splitlines():
        m = re.match(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m:
            ins[int(m.group(1), 16)] = (m.group(2), m.group(3).split("#")[0].strip())
    return ins


def operands(text):
    # split at commas outside parentheses
    ops, depth, cur = [], 0, ""
    for ch in text:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "," and depth == 0:
            ops.append(cur.strip())
            cur = ""
        else:
            cur += ch
    if cur.strip():
        ops.append(cur.strip())
    return ops


def classify(mn, ops_text):
    ops = operands(ops_text)
    mem = [("(" in o) or (re.match(r"^-?0x[0-9a-f]+$", o) is not None and not o.startswith("$"))
           for o in ops]
    is_lea = mn.startswith("lea")
    compare = mn.startswith(("cmp", "test", "ucomi", "comi", "vucomi", "vcomi", "bt"))
    load = store = False
    if not is_lea and not mn.startswith(("nop", "j", "call", "ret")):
        if mn.startswith("push"):
            store = True
        elif mn.startswith("pop"):
            load = True
        elif ops:
            if compare:
                load = any(mem)
            else:
                store = mem[-1]
                load = any(mem[:-1]) or (store and not mn.startswith(("mov", "vmov")))
    if mn.startswith("call"):
        kind = "call"
    elif mn.startswith(("j", "ret")):
        kind = "branch"
    elif DIVSQRT.match(mn):
        kind = "div/sqrt"
    elif FP_ARITH.match(mn):
        kind = "fp arithmetic"
    elif SHUFFLE.match(mn):
        kind = "vector shuffle"
    elif VMOVE.match(mn) and not any(mem):
        kind = "vector register move"
    elif (VMOVE.match(mn) or mn.startswith("mov")) and any(mem):
        kind = "load or store only"
    else:
        kind = "integer / other"
    return kind, load, store


FLOP = re.compile(r"^v?(add|sub|mul)(sd|pd)$")
FMA = re.compile(r"^vf(n?)m(add|sub)[0-9]{3}(sd|pd)$")


def elements(mn, ops_text):
    """The lanes an arithmetic instruction on doubles works on."""
    if mn.endswith("sd"):
        return 1
    return 4 if "%ymm" in ops_text else 2


def element_kind(mn):
    if FMA.match(mn):
        return "flops (FMA: two each)"
    if FLOP.match(mn):
        return "flops (add, sub, mul)"
    if re.match(r"^v?div(sd|pd)$", mn):
        return "divisions"
    if re.match(r"^v?sqrt(sd|pd)$", mn):
        return "square roots"
    return "other floating point (compare, logic, min, max, convert, round)"


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    steps = 20001
    if "--steps" in sys.argv:
        steps = int(eval(sys.argv[sys.argv.index("--steps") + 1], {"__builtins__": {}}))
    cg, binary = args[0], args[1]
    self_cost, _calls = parse_callgrind(cg)
    ins = disassemble(binary)
    target = os.path.realpath(binary)
    kinds = collections.Counter()
    widths = collections.Counter()  # floating point by width: scalar (sd) or two lanes (pd)
    element_ops = collections.Counter()  # element operations by kind
    loads = stores = total = other_objects = 0
    for (ob, addr), cost in self_cost.items():
        if ob is None or os.path.realpath(ob) != target:
            other_objects += cost
            continue
        if addr not in ins:
            continue
        kind, load, store = classify(*ins[addr])
        kinds[kind] += cost
        if kind in ("fp arithmetic", "div/sqrt") and ins[addr][0][-2:] in ("sd", "pd"):
            widths[(kind, "scalar" if ins[addr][0].endswith("sd") else "two lanes")] += cost
        if ins[addr][0][-2:] in ("sd", "pd") and (kind in ("fp arithmetic", "div/sqrt")
                                                  or FMA.match(ins[addr][0])):
            n = elements(*ins[addr]) * (2 if FMA.match(ins[addr][0]) else 1)
            element_ops[element_kind(ins[addr][0])] += cost * n
        loads += cost * load
        stores += cost * store
        total += cost
    print(f"| class | per step | share |")
    print(f"|---|---:|---:|")
    for k, v in kinds.most_common():
        print(f"| {k} | {v / steps:.0f} | {100 * v / total:.1f}% |")
    print(f"| **the binary's own instructions** | **{total / steps:.0f}** | 100% |")
    print(f"| (other objects: libm, libc, the loader) | {other_objects / steps:.0f} | |")
    print()
    print(f"| memory operations | per step |")
    print(f"|---|---:|")
    print(f"| loads (memory source operands) | {loads / steps:.0f} |")
    print(f"| stores (memory destinations) | {stores / steps:.0f} |")
    print()
    print(f"| floating point by width | per step |")
    print(f"|---|---:|")
    for (k, w), v in sorted(widths.items()):
        print(f"| {k}, {w} | {v / steps:.0f} |")
    print()
    print(f"| element operations (lanes of each instruction) | per step |")
    print(f"|---|---:|")
    for k, v in sorted(element_ops.items()):
        print(f"| {k} | {v / steps:.1f} |")


if __name__ == "__main__":
    main()
