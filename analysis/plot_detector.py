#!/usr/bin/env python3
"""The rendered detector's corner error against obliquity, distance and blur.

    vsrobust_probe detector EXP --format json > detector.json
    plot_detector.py detector.json -o FILE.png [--table]

Reads the JSON of `vsrobust_probe detector` (tools/probe.cpp; docs/rendered.md). One panel per
board distance: the corners' per-coordinate RMS error against the board's obliquity, one colour
per defocus blur; solid the whole error (the sigma `pixel_noise_px` stands for), dashed the part
that is fixed over the frames (each corner's mean error: pixel locking), dotted the part that
varies from frame to frame (the only part a Gaussian of independent frames models). The
horizontal line is the error at the goal. With --table the cells are printed as a Markdown
table (rms, fixed, varying, excess kurtosis of the varying part, largest error).
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json", help="output of vsrobust_probe detector --format json")
    ap.add_argument("-o", "--output", required=True, help="figure file (png, pdf, svg)")
    ap.add_argument("--table", action="store_true", help="print the cells as a Markdown table")
    a = ap.parse_args()
    with open(a.json) as f:
        d = json.load(f)
    grid = d["grid"]
    distances = sorted({r["distance_m"] for r in grid})
    blurs = sorted({r["blur_px"] for r in grid})
    fig, axes = plt.subplots(1, len(distances), figsize=(4.2 * len(distances), 3.6), sharey=True,
                             squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, dist in zip(axes[0], distances):
        for k, b in enumerate(blurs):
            rows = sorted((r for r in grid if r["distance_m"] == dist and r["blur_px"] == b),
                          key=lambda r: r["obliquity_deg"])
            x = [r["obliquity_deg"] for r in rows]
            c = colours[k % len(colours)]
            ax.plot(x, [r["rms_px"] for r in rows], "-o", color=c, label=f"blur {b:g} px")
            ax.plot(x, [r["fixed_rms_px"] for r in rows], "--", color=c)
            ax.plot(x, [r["varying_rms_px"] for r in rows], ":", color=c)
        ax.axhline(d["goal"]["rms_px"], color="grey", lw=0.8)
        ax.set_title(f"board at {dist:g} m")
        ax.set_xlabel("obliquity (deg)")
        ax.set_yscale("log")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("corner error per coordinate, RMS (px)")
    axes[0][0].legend(fontsize=8, title="solid: all, dashed: fixed, dotted: varying",
                      title_fontsize=7)
    fig.suptitle(f"rendered detector, sensor noise {d['sensor_noise']:g} grey levels, "
                 f"{d['frames_per_cell']} frames a cell (grey: the goal)", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.output, dpi=110)
    if a.table:
        print("| distance (m) | obliquity (deg) | blur (px) | detected | rms (px) | fixed | "
              "varying | varying excess kurtosis | max (px) |")
        print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        g = d["goal"]
        cells = [("goal", "", g)] + [(f"{r['distance_m']:g}", f"{r['obliquity_deg']:g}", r)
                                     for r in grid]
        for dist, ob, r in cells:
            print(f"| {dist} | {ob} | {r['blur_px']:g} | {r['detected']}/{r['frames']} | "
                  f"{r['rms_px']:.3f} | {r['fixed_rms_px']:.3f} | {r['varying_rms_px']:.3f} | "
                  f"{r['varying_excess_kurtosis']:.2f} | {r['max_px']:.3f} |")


if __name__ == "__main__":
    main()
