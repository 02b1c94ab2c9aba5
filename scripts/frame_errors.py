#!/usr/bin/env python3
"""Per-axis error of frame-to-frame motions against the ground truth (docs/bias.md).

  python3 scripts/frame_errors.py GT.txt EST.txt [EST.txt ...] [--frames=A-B,C-D]

For each estimate (KITTI pose rows) and each frame range, prints the mean and RMS over the frames of the
rotation error of each motion, R_gt^T R_est as a small rotation vector about the camera's x (pitch), y (yaw) and
z (roll) axes in millidegrees, and the translation error t_est - t_gt along x, y, z in millimetres. A mean well
away from zero is a bias of the estimate (or of the ground truth, when every system shares it); the RMS is its
noise plus that bias. Default ranges: 0-12 and 12-50 (KITTI 06's ground truth is extrapolated before frame 12,
where every system shows the same 50 mdeg roll error).
"""
import sys

import numpy as np


def load(path, count):
    rows = np.loadtxt(path)[:count]
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :] = rows.reshape(-1, 3, 4)
    return poses


def motions(poses):
    return [np.linalg.inv(a) @ b for a, b in zip(poses, poses[1:])]


def rotation_mdeg(r):
    # First-order rotation vector of a small rotation: the skew part of R.
    return np.degrees(np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2) * 1000


def main(argv):
    ranges = [(0, 12), (12, 50)]
    paths = []
    for arg in argv:
        if arg.startswith("--frames="):
            ranges = [tuple(int(x) for x in r.split("-")) for r in arg.split("=", 1)[1].split(",")]
        else:
            paths.append(arg)
    if len(paths) < 2:
        sys.exit(__doc__)
    count = max(hi for _, hi in ranges) + 1
    truth = motions(load(paths[0], count))
    print("| estimate | motions | rotation error mean (x, y, z) mdeg | RMS | translation error mean (x, y, z) mm | RMS |")
    print("|---|---|---|---|---|---|")
    for path in paths[1:]:
        est = motions(load(path, count))
        if len(est) < len(truth):
            sys.exit(f"error: {path}: {len(est) + 1} poses, {len(truth) + 1} needed")
        rot = np.array([rotation_mdeg(g[:3, :3].T @ e[:3, :3]) for g, e in zip(truth, est)])
        trans = np.array([(e[:3, 3] - g[:3, 3]) * 1000 for g, e in zip(truth, est)])
        for lo, hi in ranges:
            r, t = rot[lo:hi], trans[lo:hi]
            fmt = lambda v: ", ".join(f"{x:.1f}" for x in v)
            print(f"| {path} | {lo}-{hi} | {fmt(r.mean(0))} | {fmt(np.sqrt((r ** 2).mean(0)))} | "
                  f"{fmt(t.mean(0))} | {fmt(np.sqrt((t ** 2).mean(0)))} |")


if __name__ == "__main__":
    main(sys.argv[1:])
