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


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    steps = 20001
    if "--steps" in sys.argv:
        steps = int(sys.argv[sys.argv.index("--steps") + 1])
    cg, binary = args[0], args[1]
    self_cost, _calls = parse_callgrind(cg)
    ins = disassemble(binary)
    target = os.path.realpath(binary)
    kinds = collections.Counter()
    widths = collections.Counter()  # floating point by width: scalar (sd) or two lanes (pd)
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


if __name__ == "__main__":
    main()
