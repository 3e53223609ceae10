#!/usr/bin/env python3
"""The bit-flip experiment of issue 28 on a results file: N copies of FILE, each with one random
bit flipped, each given to `vsrobust check` and `vsrobust export` under an address-space limit.
Every copy must be either refused (exit 2 with a "vsrobust: error:" message) or read as the
original: `check` sound and the exported rows identical. Anything else is counted and listed:
a crash (a signal), another exit code, a silent change (sound, but other rows), a timeout.

    bitflip.py VSROBUST FILE|EXPERIMENT.json [--flips 2300] [--seed 1] [--limit-mb 1024] [--keep DIR]
               [--corpus DIR [--corpus-only]]

Prints the counts (and the peak resident memory of the children); exits 1 if any copy was
neither refused nor identical. scripts/fuzz.sh seeds the results fuzzer with such copies;
ctest bitflip_results runs a few flips.
"""
import argparse
import os
import random
import resource
import shutil
import signal
import subprocess
import sys
import tempfile


def run(cmd, limit_bytes, timeout):
    """(returncode or -signal, stdout, stderr, peak RSS in kB) of cmd under RLIMIT_AS."""
    def limit():
        if limit_bytes > 0:  # 0: none (an AddressSanitizer build reserves terabytes)
            resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=limit)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        return None, b"", b"timeout", 0
    # The children's peak resident set so far (a bound on any one of them).
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return p.returncode, out, err, peak


def flipped(original, rng):
    """A copy of the bytes with one random bit flipped, and the bit's index."""
    bit = rng.randrange(8 * len(original))
    data = bytearray(original)
    data[bit // 8] ^= 1 << (bit % 8)
    return data, bit


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("vsrobust")
    ap.add_argument("file")
    ap.add_argument("--flips", type=int, default=2300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--limit-mb", type=int, default=1024,
                    help="address-space limit of a child (0: none)")
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--keep", help="copy the files of unexpected outcomes here")
    ap.add_argument("--corpus", help="also copy every flipped file here (a fuzzer's seeds)")
    ap.add_argument("--corpus-only", action="store_true",
                    help="only write the flipped copies of FILE (a results file) to --corpus: "
                         "VSROBUST is not run")
    a = ap.parse_args()
    if a.corpus_only:
        if not a.corpus or a.file.endswith(".json"):
            sys.exit("--corpus-only needs --corpus and a results file")
        original = open(a.file, "rb").read()
        rng = random.Random(a.seed)
        for i in range(a.flips):
            with open(os.path.join(a.corpus, f"flip{i}.h5"), "wb") as f:
                f.write(flipped(original, rng)[0])
        return
    limit = a.limit_mb << 20
    work = tempfile.mkdtemp(prefix="bitflip-")
    if a.file.endswith(".json"):  # an experiment: its results file (blocks of 4 trials) is FILE
        made = os.path.join(work, "seed.h5")
        subprocess.run([a.vsrobust, "run", a.file, "-o", made, "--block", "4", "--quiet"],
                       check=True, stderr=subprocess.DEVNULL)
        a.file = made
    original = open(a.file, "rb").read()
    base = os.path.join(work, "base.h5")
    shutil.copy(a.file, base)
    code, ref, err, _ = run([a.vsrobust, "export", base], limit, a.timeout)
    if code != 0:
        sys.exit(f"the original file does not export: {err.decode(errors='replace')}")
    rng = random.Random(a.seed)
    counts = {"refused": 0, "identical": 0, "crash": 0, "other exit": 0, "silent change": 0,
              "timeout": 0}
    bad = []
    path = os.path.join(work, "flipped.h5")
    peak = 0
    for i in range(a.flips):
        data, bit = flipped(original, rng)
        with open(path, "wb") as f:
            f.write(data)
        if a.corpus:
            shutil.copy(path, os.path.join(a.corpus, f"flip{i}.h5"))
        outcome = None
        for cmd in (["check", path], ["export", path]):
            code, out, err, p = run([a.vsrobust] + cmd, limit, a.timeout)
            peak = max(peak, p)
            if code is None:
                outcome = "timeout"
            elif code < 0:
                outcome = "crash"
            elif code == 2 and b"vsrobust: error: " in err:
                outcome = "refused"
            elif code != 0:
                outcome = "other exit"
            elif cmd[0] == "export" and out != ref:
                outcome = "silent change"
            if outcome:
                break
        outcome = outcome or "identical"
        counts[outcome] += 1
        if outcome not in ("refused", "identical"):
            what = f"signal {-code}" if outcome == "crash" else f"exit {code}"
            bad.append(f"flip {i}: byte {bit // 8} bit {bit % 8}: {outcome} ({what}) in "
                       f"{cmd[0]}: {err.decode(errors='replace').strip()[-200:]}")
            if a.keep:
                os.makedirs(a.keep, exist_ok=True)
                shutil.copy(path, os.path.join(a.keep, f"flip{i}_byte{bit // 8}_bit{bit % 8}.h5"))
    shutil.rmtree(work)
    print(f"{a.flips} flips of {os.path.basename(a.file)} ({len(original)} bytes), seed {a.seed}, "
          f"address space limit {a.limit_mb} MB:")
    for k, v in counts.items():
        print(f"  {k}: {v}")
    print(f"  peak resident memory of a child: {peak // 1024} MB")
    for line in bad:
        print(line)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    main()
