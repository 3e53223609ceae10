#!/usr/bin/env python3
"""The regression digests with glibc held to its SSE2 maths code (docs/determinism.md).

  digests_sse2.py VSROBUST SOURCE_DIR

glibc chooses its sin, cos, exp, log, atan2, ... code by the processor's features when a
program starts; GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-AVX512F makes it take the code
for a processor without them. With it, digests.py must find every shipped experiment's
digests unchanged: the rows do not depend on that choice. First it checks, with the dynamic
loader's own diagnostics (`ld.so --list-diagnostics`, glibc >= 2.33), that the tunable took
effect: FMA, present on this processor, is no longer active. Where the processor has no FMA,
or the loader cannot say, that is reported and the digests still run.

Exit status: digests.py's (0: identical), or 1 when the tunable did not take effect.
"""
import os
import re
import subprocess
import sys

TUNABLES = "glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-AVX512F"
LOADER = "/lib64/ld-linux-x86-64.so.2"
FMA_BIT = 1 << 12  # CPUID leaf 1, ECX bit 12


def leaf1_ecx(env):
    """(cpuid, active) ECX words of CPUID leaf 1 as the loader reports them, or None."""
    try:
        out = subprocess.run([LOADER, "--list-diagnostics"], env=env, capture_output=True,
                             text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    words = {}
    for kind in ("cpuid", "active"):
        m = re.search(r"x86\.cpu_features\.features\[0x0\]\.%s\[0x2\]=0x([0-9a-f]+)" % kind, out)
        if not m:
            return None
        words[kind] = int(m.group(1), 16)
    return words["cpuid"], words["active"]


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    env = dict(os.environ, GLIBC_TUNABLES=TUNABLES)
    native, held = leaf1_ecx(dict(os.environ)), leaf1_ecx(env)
    if native is None or held is None:
        print("digests_sse2: the loader gives no diagnostics here; running the digests anyway")
    elif not native[0] & FMA_BIT:
        print("digests_sse2: this processor has no FMA; the digests run with glibc's own choice")
    elif held[1] & FMA_BIT:
        print(f"digests_sse2: GLIBC_TUNABLES={TUNABLES} did not take effect (FMA still active)")
        return 1
    else:
        print(f"digests_sse2: FMA active natively, inactive with GLIBC_TUNABLES={TUNABLES}")
    here = os.path.dirname(os.path.abspath(__file__))
    return subprocess.run([sys.executable, os.path.join(here, "digests.py"), sys.argv[1],
                           sys.argv[2]], env=env).returncode


if __name__ == "__main__":
    sys.exit(main())
