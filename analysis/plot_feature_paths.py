"""Feature trajectories in the image, one panel per initial pose and controller.

    /usr/bin/python3 analysis/plot_feature_paths.py OUT.h5 -o FILE.png [--max-trials N]

For a canonical task (experiments/canonical-*.json, docs/path-metrics.md) run with
"record": {"trajectories": ...}: rows are the recorded trials (one initial pose each),
columns the controllers, each panel the true pixel paths of the four target points (start
marked o, goal marked x), the image border dashed. Points that leave the image show as
paths outside the border (the loop runs on with simulation.fov = "ignore").
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

import vsresults  # noqa: E402

PANEL_IN = 2.4
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--max-trials", type=int, default=8, help="at most this many trials (rows), default 8")
    args = ap.parse_args()
    with vsresults.committed_trials(args.results) as t:
        config = t.config()
        controllers = config["controllers"]
        width, height = config["scene"].get("image_size", [640, 480])
        recorded = set(t.recorded())
        trials = sorted({k for k, _ in recorded})[: args.max_trials]
        if not trials:
            raise vsresults.InputError(f"{args.results}: no trajectories recorded "
                                       "(set record.trajectories)")
        results = {(k, name): t.result(k, name) for k, name in recorded if k in trials}
        angle = t.column("init_angle_deg")
        offset = t.column("init_translation_m")
        row_of = {int(k): i for i, k in reversed(list(enumerate(t.column("trial"))))}
    fig, axes = plt.subplots(len(trials), len(controllers), squeeze=False,
                             figsize=(PANEL_IN * len(controllers), PANEL_IN * 0.8 * len(trials)))
    for r, k in enumerate(trials):
        for c, name in enumerate(controllers):
            ax = axes[r][c]
            ax.plot([0, width, width, 0, 0], [0, 0, height, height, 0], "k--", lw=0.7)
            if (k, name) in results:
                px = results[(k, name)].pixels
                star = results[(k, name)].p_star
                for i in range(px.shape[1]):
                    colour = COLOURS[i % len(COLOURS)]
                    ax.plot(px[:, i, 0], px[:, i, 1], color=colour, lw=0.9)
                    ax.plot(px[0, i, 0], px[0, i, 1], "o", color=colour, ms=3)
                    ax.plot(star[i, 0], star[i, 1], "x", color=colour, ms=4)
            ax.set_xlim(-0.5 * width, 1.5 * width)
            ax.set_ylim(1.5 * height, -0.5 * height)  # image v axis points down
            ax.set_aspect("equal")
            ax.tick_params(labelsize=6)
            row = row_of[k]
            if r == 0:
                ax.set_title(name, fontsize=8)
            if c == 0:
                ax.set_ylabel(f"trial {k}: {angle[row]:.4g} deg, {offset[row]:.3g} m", fontsize=7)
    fig.suptitle(f"{config.get('name', args.results)}: target points in the image (px)", fontsize=9)
    fig.tight_layout()
    vsresults.write_figure(args.output, lambda: fig.savefig(args.output, dpi=110))
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
