"""Draw the analogues of Figures 2-11 of Hu, Gans, Dixon (2010) for one recorded trajectory.

    /usr/bin/python3 analysis/plot_paper_figures.py TRAJ.h5 -o DIR [--trial N]

Reads the recorded trial N (default: the first the file recorded) as a vsrobust.Result
(vsrobust.read_result: t, q, qhat, e, v, omega, pixels, V; docs/python.md) from a file written
by `vsrobust simulate -o` or `vsrobust run` with recorded trajectories, and writes to DIR:
  translation_error.png  e(t) (42)                      Figures 2, 8, 10
  quaternion_error.png   q(t) and its estimate q_hat(t)  Figures 3, 9, 11
  pixel_error_2d.png     p_i(t) in the image plane       Figure 4
  pixel_error_3d.png     p_i(t) against time in 3-D      Figure 5
  linear_velocity.png    v_c(t) (41)                     Figure 6
  angular_velocity.png   omega_c(t) (38)                 Figure 7
  lyapunov.png           V(t) (50) on a log axis
The desired pixels p_i* are the Result's p_star (the dataset /trajectories/<N>/p_star) when
the file has it; otherwise the last recorded pixels stand in for the final positions. Exit 2
on bad input (a trial the file did not record: the message lists those it did).
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

import vsresults  # noqa: E402

POINT_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


def point_colour(i):
    """The paper's four colours, then the default colour cycle."""
    return POINT_COLOURS[i] if i < len(POINT_COLOURS) else f"C{i % 10}"


DPI = 120


# The trajectory arrays of a vsrobust.Result that the figures draw (the leading axis is time).
TRAJECTORY_FIELDS = ("t", "q", "qhat", "e", "v", "omega", "pixels", "V")


def trajectory_data(result):
    """The arrays of a recorded trial (a vsrobust.Result) for the figures: TRAJECTORY_FIELDS,
    'p_star' (N x 2, or None) and 'image_size' ((width, height) px from the experiment's
    scene.image_size, or None)."""
    data = {name: np.asarray(getattr(result, name), dtype=float) for name in TRAJECTORY_FIELDS}
    data["p_star"] = None if result.p_star is None else np.asarray(result.p_star, dtype=float)
    data["image_size"] = image_size(result.config)
    return data


def read_trajectory(path, trial=None):
    """trajectory_data of a recorded trial of a results file: `trial`, else the first the file
    recorded (vsrobust.recorded); InputError naming the recorded trials if it has not that one."""
    recorded = vsresults.vsrobust.recorded(path)
    if not recorded:
        raise vsresults.InputError(f"{path}: no recorded trajectory (record trajectories with "
                                   "`vsrobust simulate -o` or record.trajectories > 0)")
    return trajectory_data(vsresults.vsrobust.read_result(
        path, recorded[0][0] if trial is None else trial))


def image_size(config):
    """(width, height) in px from an experiment's scene.image_size, or None."""
    try:
        size = config["scene"]["image_size"]
        width, height = float(size[0]), float(size[1])
    except (KeyError, IndexError, TypeError, ValueError):
        return None
    return (width, height) if width > 0 and height > 0 else None


def stacked(t, values, labels, title, units, filename):
    """One subplot per column of values against t, sharing the time axis."""
    count = values.shape[1]
    fig, axes = plt.subplots(count, 1, sharex=True, figsize=(7, 1.7 * count + 1.0))
    for k, ax in enumerate(axes):
        ax.plot(t, values[:, k], color="tab:blue", lw=1.2)
        ax.set_ylabel(labels[k] + (f" [{units}]" if units else ""))
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def quaternion_figure(t, q, qhat, filename):
    """q0, q_v1..3 (19) with the estimate q_hat (28)(29) dashed; four stacked subplots."""
    labels = (r"$q_0$", r"$q_{v1}$", r"$q_{v2}$", r"$q_{v3}$")
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(7, 7.8))
    for k, ax in enumerate(axes):
        ax.plot(t, q[:, k], color="tab:blue", lw=1.2, label="true $q$")
        ax.plot(t, qhat[:, k], color="tab:orange", lw=1.0, ls="--", label=r"estimate $\hat q$")
        ax.set_ylabel(labels[k])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Quaternion rotation error")
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def final_pixels(data):
    """The '*' positions: the desired pixels if the file has them, else the last row."""
    return data["p_star"] if data["p_star"] is not None else data["pixels"][-1]


def final_label(data):
    return r"desired $p_i^*$ (*)" if data["p_star"] is not None else "final position (*)"


ZOOM_BELOW = 0.25  # trajectories spanning less than this share of the image get a zoomed inset


def zoom_inset(ax, data, pixels, final, size):
    """A magnified inset of the trajectories when they fill a small part of the image, in the
    corner of the image farthest from them."""
    pts = np.concatenate([pixels.reshape(-1, 2), np.asarray(final).reshape(-1, 2)])
    pts = pts[np.isfinite(pts).all(axis=1)]
    if pts.size == 0:
        return
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    if np.any(hi - lo >= ZOOM_BELOW * np.asarray(size)):
        return
    centre = 0.5 * (lo + hi) / np.asarray(size)  # image fractions, v downwards
    # Axes fractions have y upwards while the image axis is inverted: v = 0 is at the top.
    x0 = 0.05 if centre[0] > 0.5 else 0.53
    y0 = 0.53 if centre[1] > 0.5 else 0.05
    inset = ax.inset_axes([x0, y0, 0.42, 0.42])
    for i in range(pixels.shape[1]):
        c = point_colour(i)
        inset.plot(pixels[:, i, 0], pixels[:, i, 1], color=c, lw=1.2)
        inset.plot(*pixels[0, i], "o", color=c, mfc="none", ms=7, mew=1.2)
        inset.plot(*final[i], "*", color=c, ms=9)
    pad = 0.1 * max(hi - lo) + 0.5
    inset.set_xlim(lo[0] - pad, hi[0] + pad)
    inset.set_ylim(hi[1] + pad, lo[1] - pad)  # inverted, as the image
    inset.set_aspect("equal", adjustable="datalim")
    inset.tick_params(labelsize="x-small")
    inset.set_title("zoomed", fontsize="x-small")
    ax.indicate_inset_zoom(inset, edgecolor="0.4")


def pixel_2d_figure(data, filename):
    """Figure 4: the four feature points' image trajectories, 'o' initial, '*' final."""
    pixels, final = data["pixels"], final_pixels(data)
    fig, ax = plt.subplots(figsize=(7, 6))
    for i in range(pixels.shape[1]):
        c = point_colour(i)
        ax.plot(pixels[:, i, 0], pixels[:, i, 1], color=c, lw=1.2, label=f"$p_{i + 1}$")
        ax.plot(*pixels[0, i], "o", color=c, mfc="none", ms=9, mew=1.5)
        ax.plot(*final[i], "*", color=c, ms=12)
    ax.plot([], [], "ko", mfc="none", label="initial position (o)")
    ax.plot([], [], "k*", label=final_label(data))
    size = data.get("image_size")
    if size:  # the image border: how close the features come to leaving the view
        ax.add_patch(Rectangle((0, 0), size[0], size[1], fill=False, ec="0.3", lw=1.5, ls="--",
                               label=f"image border ({size[0]:g} × {size[1]:g} px)"))
        ax.set_xlim(min(-0.02 * size[0], np.nanmin(pixels[..., 0])), max(1.02 * size[0], np.nanmax(pixels[..., 0])))
        ax.set_ylim(min(-0.02 * size[1], np.nanmin(pixels[..., 1])), max(1.02 * size[1], np.nanmax(pixels[..., 1])))
        zoom_inset(ax, data, pixels, final, size)
    ax.set_xlabel("u [px]")
    ax.set_ylabel("v [px]")
    ax.invert_yaxis()  # image convention: v grows downwards
    ax.set_aspect("equal", adjustable="box" if size else "datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(r"Image-space trajectories $p_i(t)$ towards $p_i^*$")
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def pixel_3d_figure(data, filename):
    """Figure 5: (u, v) of each feature point against time, 'o' initial, '*' final."""
    t, pixels, final = data["t"], data["pixels"], final_pixels(data)
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(projection="3d")
    for i in range(pixels.shape[1]):
        c = point_colour(i)
        ax.plot(t, pixels[:, i, 0], pixels[:, i, 1], color=c, lw=1.2, label=f"$p_{i + 1}$")
        ax.plot([t[0]], [pixels[0, i, 0]], [pixels[0, i, 1]], "o", color=c, mfc="none", ms=8)
        ax.plot([t[-1]], [final[i, 0]], [final[i, 1]], "*", color=c, ms=11)
    ax.plot([], [], [], "ko", mfc="none", label="initial position (o)")
    ax.plot([], [], [], "k*", label=final_label(data))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("u [px]")
    ax.set_zlabel("v [px]")
    ax.invert_zaxis()  # image convention: v grows downwards
    ax.legend(loc="upper left", fontsize="small")
    ax.set_title(r"Image-space trajectories $p_i(t)$ against time")
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def lyapunov_figure(t, V, filename):
    """V(t) of (50) on a logarithmic axis (non-positive samples are not drawn)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    positive = V > 0
    ax.semilogy(t[positive], V[positive], color="tab:blue", lw=1.2)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("V")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(r"Lyapunov function $V(t)$ (50)")
    fig.tight_layout()
    fig.savefig(filename, dpi=DPI)
    plt.close(fig)


def write_figures(data, out_dir):
    """Draw every figure into out_dir; returns the paths written."""
    t = data["t"]
    figures = {
        "translation_error.png": lambda f: stacked(
            t, data["e"], (r"$e_1$", r"$e_2$", r"$e_3$"),
            r"Unitless translation error between $m_1(t)$ and $m_1^*$", "", f),
        "quaternion_error.png": lambda f: quaternion_figure(t, data["q"], data["qhat"], f),
        "pixel_error_2d.png": lambda f: pixel_2d_figure(data, f),
        "pixel_error_3d.png": lambda f: pixel_3d_figure(data, f),
        "linear_velocity.png": lambda f: stacked(
            t, data["v"], (r"$v_{c1}$", r"$v_{c2}$", r"$v_{c3}$"),
            r"Linear camera velocity control input $v_c$", "m/s", f),
        "angular_velocity.png": lambda f: stacked(
            t, data["omega"], (r"$\omega_{c1}$", r"$\omega_{c2}$", r"$\omega_{c3}$"),
            r"Angular camera velocity control input $\omega_c$", "rad/s", f),
        "lyapunov.png": lambda f: lyapunov_figure(t, data["V"], f),
    }
    written = []
    for name, draw in figures.items():
        filename = os.path.join(out_dir, name)
        draw(filename)
        written.append(filename)
    return written


def main():
    parser = argparse.ArgumentParser(
        description="Draw the paper's Figures 2-11 (and V) for one recorded trajectory.")
    parser.add_argument("traj", metavar="TRAJ.h5", help="file with /trajectories/<trial>/")
    parser.add_argument("-o", "--output", metavar="DIR", required=True,
                        help="directory for the PNGs (created if needed)")
    parser.add_argument("--trial", type=int, default=None, metavar="N",
                        help="trial whose trajectory to draw (default: the first recorded)")
    args = parser.parse_args()

    data = read_trajectory(args.traj, args.trial)
    out_dir = vsresults.make_output_dir(args.output)
    for name in write_figures(data, out_dir):
        print(name)
    return 0


if __name__ == "__main__":
    vsresults.run_main(main)
