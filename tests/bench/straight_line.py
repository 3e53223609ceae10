#!/usr/bin/env python3
"""Time straight-line code without dependencies, as a function of its length.

docs/performance.md compares the image-mode step (about 3 300 instructions of straight-line
code, each run once a step) with code of the same size and similar encoding whose
instructions do not depend on each other: a loop around N instructions cycling through
`addsd m64, xmm` / `mulsd xmm, xmm` / two `add imm32, r64` on independent registers.
Prints the clock (a chain of dependent integer additions, one cycle each) and, for each N,
instructions per cycle and ns per instruction (the minimum over 5 runs of ~2e8 instructions).

Usage: /usr/bin/python3 tests/bench/straight_line.py [N ...]   (default: 512 to 8192)
Needs g++ (x86-64).
"""
import os
import subprocess
import sys
import tempfile

sizes = [int(x) for x in sys.argv[1:]] or [512, 1024, 1536, 2048, 3072, 3584, 4096, 5120, 6144, 8192]
fregs = [f'%xmm{i}' for i in range(2, 16)]
iregs = ['%r8', '%r9', '%r10', '%r11', '%rcx', '%rdx', '%rsi', '%rax']
asm = ['.text']
for n in sizes:
    asm += [f'.p2align 6', f'.globl block{n}', f'.type block{n},@function', f'block{n}:', '1:']
    for i in range(n):
        k = i % 4
        if k == 0:
            asm.append(f'  addsd 8(%rsp), {fregs[(i // 4) % 14]}')
        elif k == 1:
            asm.append(f'  mulsd %xmm1, {fregs[(i // 4 + 7) % 14]}')
        else:
            asm.append(f'  add $1000, {iregs[(i // 2) % 8]}')
    asm += ['  dec %rdi', '  jnz 1b', '  ret']
asm += ['.globl chain', '.type chain,@function', 'chain:', '1:']
asm += ['  add $1, %rax'] * 1000
asm += ['  dec %rdi', '  jnz 1b', '  ret', '.section .note.GNU-stack,"",@progbits']
cpp = ['#include <chrono>', '#include <cstdio>', 'extern "C" {']
cpp += [f'void block{n}(long);' for n in sizes] + ['void chain(long);', '}']
cpp.append('static double t(void (*f)(long), long it) { auto a = std::chrono::steady_clock::now();'
           ' f(it); return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count(); }')
cpp.append('int main() { double best = 1e9; for (int r = 0; r < 5; r++) { double x = t(chain, 200000);'
           ' if (x < best) best = x; } double cyc = best / (200000 * 1000.0);'
           ' std::printf("cycle %.4f ns (%.2f GHz)\\n", cyc * 1e9, 1 / cyc / 1e9);')
for n in sizes:
    it = max(1, 200000000 // n)
    cpp.append(f'{{ double b = 1e9; for (int r = 0; r < 5; r++) {{ double x = t(block{n}, {it}); if (x < b) b = x; }}'
               f' std::printf("N = %5d  IPC %.2f  ns per instruction %.4f\\n", {n}, {n}.0 * {it} / (b / cyc),'
               f' b / ({n}.0 * {it}) * 1e9); }}')
cpp.append('}')
with tempfile.TemporaryDirectory() as d:
    open(os.path.join(d, 'blocks.s'), 'w').write('\n'.join(asm) + '\n')
    open(os.path.join(d, 'main.cpp'), 'w').write('\n'.join(cpp) + '\n')
    exe = os.path.join(d, 'straight_line')
    subprocess.run(['g++', '-O2', os.path.join(d, 'main.cpp'), os.path.join(d, 'blocks.s'), '-o', exe], check=True)
    subprocess.run([exe], check=True)
