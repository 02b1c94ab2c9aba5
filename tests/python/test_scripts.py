"""The analysis scripts of docs/bias.md, run as a user runs them."""
import os
import subprocess
import sys
import unittest

import numpy as np

import cforb_testing


def curve_poses(count=60):
    """world_from_cam of a camera driving 1.2 m per frame along a gentle left curve."""
    poses = []
    for i in range(count):
        heading = 0.01 * i
        pose = np.eye(4)
        pose[:3, :3] = [[np.cos(heading), 0, np.sin(heading)], [0, 1, 0], [-np.sin(heading), 0, np.cos(heading)]]
        pose[:3, 3] = [sum(1.2 * np.sin(0.01 * k) for k in range(i)), 0.0,
                       sum(1.2 * np.cos(0.01 * k) for k in range(i))]
        poses.append(pose)
    return np.array(poses)


def write_poses(path, poses):
    np.savetxt(path, poses[:, :3, :].reshape(len(poses), 12))


class RotatedFrameEvalTest(unittest.TestCase):
    def run_raw(self, *args):
        script = os.path.join(cforb_testing.source_dir(), "scripts", "rotated_frame_eval.py")
        env = dict(os.environ, CFORB_TOOLS_DIR=os.path.dirname(cforb_testing.tool("cforb_eval")))
        return subprocess.run([sys.executable, script, *args], capture_output=True, text=True, env=env)

    def run_script(self, *args):
        out = self.run_raw(*args)
        self.assertEqual(out.returncode, 0, out.stderr)
        return [float(line.split("|")[2]) for line in out.stdout.splitlines()[2:]]

    def test_a_missing_or_malformed_file_is_one_error_line(self):
        tmp = cforb_testing.temp_dir("rotated_frame_bad")
        gt, short = os.path.join(tmp, "gt.txt"), os.path.join(tmp, "short.txt")
        write_poses(gt, curve_poses(5))
        with open(short, "w") as f:
            f.write("1 2 3\n")
        for est, what in ((os.path.join(tmp, "missing.txt"), "cannot read"), (short, "3 numbers per row")):
            out = self.run_raw(gt, "0", "0", est)
            self.assertEqual(out.returncode, 1, out.stderr)
            lines = out.stderr.strip().splitlines()
            self.assertEqual(len(lines), 1, out.stderr)
            self.assertTrue(lines[0].startswith("error: " + est), lines[0])
            self.assertIn(what, lines[0])

    def test_an_estimate_in_the_rotated_frame_scores_zero_only_against_that_frame(self):
        tmp = cforb_testing.temp_dir("rotated_frame")
        gt, est, rotated = (os.path.join(tmp, name) for name in ("gt.txt", "est.txt", "rotated.txt"))
        poses = curve_poses()
        write_poses(gt, poses)
        # The estimate is the truth seen from a frame turned by 300 mdeg of yaw and -200 of pitch.
        self.run_script(gt, "300", "-200", gt, "--write=" + rotated)
        os.replace(rotated, est)
        as_given, matching, other = (self.run_script(gt, yaw, pitch, est)[0]
                                     for yaw, pitch in (("0", "0"), ("300", "-200"), ("-300", "200")))
        # A 0.36 deg turn of the direction of travel is about 0.6 % of the path; measured 0.679, 0 and 1.358.
        self.assertGreater(as_given, 0.5)
        self.assertLess(matching, 1e-6)
        self.assertGreater(other, 1.9 * as_given)


if __name__ == "__main__":
    unittest.main()
