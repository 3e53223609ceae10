#!/usr/bin/env python3
"""Which homography's consensus set breaks RANSAC in docs/outliers.md's 20% timeouts.

A diagnostic, run by hand (not by ctest): it needs a build with scripts/ransac-diagnosis.patch
applied, whose add_outliers prints every displaced pixel ("O step t|v index") and whose
measurement prints both RANSAC consensus sets ("M v inliers/M: excluded... t inliers/N:
excluded...") to stderr when COV_DEBUG is set, and which draws the outliers on one set only
when COV_ONLY is "targets" or "vanishing" (the same draws as with both).

  git apply scripts/ransac-diagnosis.patch
  cmake -S . -B build-diag -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF
  cmake --build build-diag --target vsrobust
  git apply -R scripts/ransac-diagnosis.patch
  vsrobust run experiments/lab-outliers.json --set simulation.homography=ransac \\
      --set simulation.vanishing_homography=ransac -o ransac.h5
  /usr/bin/python3 scripts/ransac_diagnosis.py build-diag/vsrobust ransac.h5

For every timeout at the rate 20% of ransac.h5 it reruns the trial with the diagnostic build,
and over the frames of the steady window (the last steady_window_s of t_max) counts the frames
whose vanishing or target consensus set holds a displaced pixel, against the frames that kick
the loop (|v| > 0.1 m/s just after the frame), and the number of displaced vanishing pixels in
each kick frame.
"""
import collections
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

EXPERIMENT = os.path.join(os.path.dirname(__file__), "..", "experiments", "lab-outliers.json")
RANSAC = ["--set", "simulation.homography=ransac", "--set", "simulation.vanishing_homography=ransac"]


def frames_of(stderr):
    """(step, displaced targets, displaced vanishing, excluded vanishing, excluded targets)."""
    frames, cur_t, cur_v, step = [], set(), set(), None
    for line in stderr.splitlines():
        w = line.split()
        if w and w[0] == "O":
            step = int(w[1])
            (cur_t if w[2] == "t" else cur_v).add(int(w[3]))
        elif w and w[0] == "M":
            i_t = w.index("t")
            frames.append((step, cur_t, cur_v, {int(x) for x in w[3:i_t]},
                           {int(x) for x in w[i_t + 2:]}))
            cur_t, cur_v = set(), set()
    return frames


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    diag, results = sys.argv[1], sys.argv[2]
    with h5py.File(results, "r") as f:
        t = f["trials"]
        n = int(f.attrs["rows_committed"])
        sel = (t["outlier_rate"][:n] == 0.2) & (t["status"][:n] == 1)
        trials = [int(k) for k in t["trial"][:n][sel]]
        config = json.loads(f.attrs["config"])
    sim = config["simulation"]
    window_start = sim["t_max"] - sim["steady_window_s"]
    n_v, n_t = len(config["scene"]["vanishing"]), len(config["scene"]["points"])
    counts, displaced_in_kicks = collections.Counter(), collections.Counter()
    with tempfile.TemporaryDirectory() as tmp:
        for k in trials:
            out = os.path.join(tmp, f"t{k}.h5")
            p = subprocess.run([diag, "simulate", EXPERIMENT, "--trial", str(k), *RANSAC, "--set",
                                "record.every=1", "-o", out, "--force"],
                               env=dict(os.environ, COV_DEBUG="1"), stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True, check=True)
            with h5py.File(out, "r") as f:
                g = f["trajectories"][str(k)]
                time, v = g["t"][:], np.linalg.norm(g["v"][:], axis=1)
            dt = time[1] - time[0]
            for step, out_t, out_v, ex_v, ex_t in frames_of(p.stderr):
                if step is None or step * dt < window_start:
                    continue
                v_bad = bool((set(range(n_v)) - ex_v) & out_v)
                t_bad = bool((set(range(n_t)) - ex_t) & out_t)
                kick = v[min(step + 5, len(v) - 1)] > 0.1
                counts[(kick, v_bad, t_bad)] += 1
                if kick:
                    displaced_in_kicks[len(out_v)] += 1
    print(f"{len(trials)} timeouts at the rate 20%; frames of their steady windows:")
    for (kick, v_bad, t_bad), c in sorted(counts.items()):
        print(f"  kick {int(kick)}, vanishing consensus holds an outlier {int(v_bad)}, "
              f"target consensus holds an outlier {int(t_bad)}: {c}")
    print("displaced vanishing pixels (of %d) in the kick frames: %s" %
          (n_v, dict(sorted(displaced_in_kicks.items()))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
