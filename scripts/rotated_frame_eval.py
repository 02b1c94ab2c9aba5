#!/usr/bin/env python3
"""Scores estimates against the ground truth seen from a camera frame rotated by a constant Q (docs/bias.md).

  python3 scripts/rotated_frame_eval.py GT.txt YAW_MDEG PITCH_MDEG EST.txt [EST.txt ...] [--lengths=5,10,20,30,40]
      [--step=1] [--write=ROTATED_GT.txt]

A constant rotation Q between the frame the camera really moves in and the frame its ground truth is given in
(an extrinsic calibration error somewhere in the chain camera -> LiDAR -> IMU) turns every ground-truth motion T
into Q T Q^T: its rotation barely changes, its translation turns by Q. A visual odometry cannot observe Q, so it
shows up as a constant per-frame translation error (scripts/frame_errors.py) shared by every system that measures
in the rotated frame. This script conjugates the ground truth by Q = R_y(yaw) R_x(pitch) (camera axes: x right,
y down, z forward; millidegrees) and prints each estimate's devkit t_err / r_err with build/tools/cforb_eval.
--write also saves the rotated ground truth (all its rows), e.g. as poses/NN.txt of a copy of the dataset root for
build/tools/cforb_bias --root=COPY. A diagnostic: a Q fitted to the ground truth is not a fix. cforb_eval is
taken from $CFORB_TOOLS_DIR, else build/tools.
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

TOOLS = os.environ.get("CFORB_TOOLS_DIR",
                       os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "tools"))
EVAL = os.path.join(TOOLS, "cforb_eval")


def load(path):
    try:
        rows = np.loadtxt(path, ndmin=2)
    except (OSError, ValueError) as e:
        sys.exit(f"error: {path}: cannot read KITTI poses ({e})")
    if rows.shape[1] != 12:
        sys.exit(f"error: {path}: {rows.shape[1]} numbers per row, KITTI poses have 12")
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :] = rows.reshape(-1, 3, 4)
    return poses


def save(path, poses):
    np.savetxt(path, poses[:, :3, :].reshape(len(poses), 12), fmt="%.9e")


def frame_rotation(yaw_mdeg, pitch_mdeg):
    yaw, pitch = np.radians(yaw_mdeg / 1000), np.radians(pitch_mdeg / 1000)
    r_y = np.array([[np.cos(yaw), 0, np.sin(yaw)], [0, 1, 0], [-np.sin(yaw), 0, np.cos(yaw)]])
    r_x = np.array([[1, 0, 0], [0, np.cos(pitch), -np.sin(pitch)], [0, np.sin(pitch), np.cos(pitch)]])
    q = np.eye(4)
    q[:3, :3] = r_y @ r_x
    return q


def main(argv):
    options = {"lengths": "5,10,20,30,40", "step": "1", "write": ""}
    positional = []
    for arg in argv:
        if arg.startswith("--") and "=" in arg and arg[2:].split("=", 1)[0] in options:
            key, value = arg[2:].split("=", 1)
            options[key] = value
        else:
            positional.append(arg)
    if len(positional) < 4:
        sys.exit(__doc__)
    gt_path, yaw, pitch, estimates = positional[0], float(positional[1]), float(positional[2]), positional[3:]
    q = frame_rotation(yaw, pitch)
    rotated = np.array([q @ pose @ q.T for pose in load(gt_path)])
    if options["write"]:
        save(options["write"], rotated)
    print(f"| estimate | t_err % (Q: yaw {yaw:g}, pitch {pitch:g} mdeg) | r_err deg/m |")
    print("|---|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for path in estimates:
            count = len(load(path))
            gt_file = os.path.join(tmp, "gt.txt")
            save(gt_file, rotated[:count])
            out = subprocess.run([EVAL, "--gt=" + gt_file, "--est=" + path, "--lengths=" + options["lengths"],
                                  "--step=" + options["step"], "--json"], capture_output=True, text=True)
            if out.returncode != 0:
                sys.exit(f"error: {path}: cforb_eval failed: {out.stderr.strip()}")
            result = json.loads(out.stdout)
            print(f"| {path} | {result['t_err_percent']:.3f} | {result['r_err_deg_per_m']:.4f} |")


if __name__ == "__main__":
    main(sys.argv[1:])
