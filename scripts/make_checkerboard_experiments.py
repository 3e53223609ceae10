#!/usr/bin/env python3
"""Writes experiments/lab-checkerboard.json, lab-checkerboard-3x3.json and lab-checkerboard-corners.json
(issue 16).

The lab scene (docs/scenes.md) with a 7 x 5 checkerboard of 3 cm squares (35 corners, centred on
the target origin) and 12 vanishing directions evenly spaced on the circle through the lab's four
([+-0.2, +-0.2, 1]: radius 0.2 sqrt 2 about the optical axis, from 45 deg in 30 deg steps), the
homographies by the normalised DLT; and the same trials with only the board's four outer corners,
the lab's four vanishing directions and the minimal four-point solution. Point 0 of both is the
corner (+0.09, +0.06), the regulated point.

The N = 9 variant (lab-checkerboard-3x3) is a 3 x 3 board with the 7 x 5 board's outer extent
(18 x 12 cm: spacing 9 cm in x, 6 cm in y), so its points are a subset of the 35 and contain the four
corners (4 < 9 < 35 nested, the same extent and the same regulated point 0): a comparison of N, not of
the board's size. It keeps the 7 x 5 board's 12 vanishing directions and the DLT, so against the 35-point
board only the target points differ (the same directions, the same visibility, hence the same initial
poses and redraws); the rotation error, which only the vanishing points feed, is the board's.
Run: python3 scripts/make_checkerboard_experiments.py
"""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "experiments")


def board():
    xs = [0.09 - 0.03 * i for i in range(7)]
    ys = [0.06 - 0.03 * j for j in range(5)]
    return [[round(x, 10), round(y, 10), 0] for y in ys for x in xs]


def board3x3():
    return [[x, y, 0] for y in (0.06, 0.0, -0.06) for x in (0.09, 0.0, -0.09)]


def corners():
    return [[0.09, 0.06, 0], [0.09, -0.06, 0], [-0.09, -0.06, 0], [-0.09, 0.06, 0]]


def circle(m):
    r = 0.2 * math.sqrt(2)
    return [[round(r * math.cos(math.radians(45 + 360 / m * k)), 12),
             round(r * math.sin(math.radians(45 + 360 / m * k)), 12), 1] for k in range(m)]


def experiment(name, description, points, vanishing, method, noise):
    return {
        "name": name,
        "description": description,
        "seed": 16,
        "trials": 200,
        "sampler": "random",
        "scene": {
            "preset": "custom",
            "A": [[800, 0, 320], [0, 800, 240], [0, 0, 1]],
            "points": points,
            "vanishing": vanishing,
            "regulated_point": 0,
            "desired_pose": {"rotation_sequence_deg": [["x", 15]], "translation_m": [0, 0, 0.6]},
            "image_size": [640, 480],
        },
        "calibration": {
            "alpha_scale": {"dist": "uniform", "min": 0.7, "max": 1.4},
            "u0_offset_px": {"dist": "uniform", "min": -20, "max": 20},
            "v0_offset_px": {"dist": "uniform", "min": -20, "max": 20},
        },
        "gains": {"k_omega": 5, "k_v1": 2, "k_v2": 3},
        "initial_pose": {
            "model": "about_centre",
            "rotation_angle_deg": {"dist": "uniform", "min": 0, "max": 40},
            "translation_offset_m": {"dist": "uniform", "min": 0, "max": 0.15},
        },
        "simulation": {
            "dt": 0.001, "t_max": 20, "frame_rate_hz": 30, "pixel_noise_px": noise,
            "fov": "fail", "tol_qv": 0.01, "tol_e": 0.01, "steady_window_s": 5,
            "homography": method, "vanishing_homography": method,
        },
        "bounds": {"z1_star_max": 0.7, "m1_star_norm_max": 1.05},
    }


def main():
    common = ("the lab camera (640 x 480, f = 800 px) at the lab's desired pose, a 30 Hz camera with {} px "
              "Gaussian pixel noise, focal-length error in [0.7, 1.4] and principal-point error within +-20 px, "
              "random initial poses up to 40 deg and 0.15 m, the field of view enforced; practical convergence "
              "(||q_v||, ||e|| < 0.01 over the last 5 s of 20 s). Issue 16; docs/targets.md.")
    files = {
        "lab-checkerboard": experiment(
            "lab-checkerboard",
            "A 7 x 5 checkerboard of 3 cm squares (35 corners) and 12 vanishing directions on the circle through "
            "the lab's four, both homographies by the normalised DLT: " + common.format(0.5),
            board(), circle(12), "dlt", 0.5),
        "lab-checkerboard-3x3": experiment(
            "lab-checkerboard-3x3",
            "The same trials as lab-checkerboard with a 3 x 3 board of the same outer extent (9 corners: the "
            "7 x 5 board's corners at x = +-0.09, 0 and y = +-0.06, 0 m), the same 12 vanishing directions, both "
            "homographies by the normalised DLT: " + common.format(0.5),
            board3x3(), circle(12), "dlt", 0.5),
        "lab-checkerboard-corners": experiment(
            "lab-checkerboard-corners",
            "The same trials as lab-checkerboard with only the board's four outer corners, the lab's four "
            "vanishing directions and the minimal four-point homographies: " + common.format(0.5),
            corners(), circle(4), "minimal", 0.5),
    }
    for name, e in files.items():
        with open(os.path.join(OUT, name + ".json"), "w") as f:
            json.dump(e, f, indent=2)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
