"""KITTI 06 from Python: the sequence object, identity with cforb_run, evaluation equal to cforb_eval."""
import json
import os
import unittest

import numpy as np

import cforb
from cforb_testing import (data_root_or_skip, kitti_rows, read_rows, run_tool, source_dir, temp_dir,
                           track_sequence)

LENGTHS = [5, 10, 20, 30, 40]  # configs/kitti.flags


class KittiTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = temp_dir("kitti")

    def open06(self):
        root = data_root_or_skip(self)
        return root, cforb.open_kitti(os.path.join(root, "kitti"), 6)

    def test_sequence(self):
        _, seq = self.open06()
        self.assertEqual((seq.name, len(seq)), ("06", 51))
        calib = seq.calibration
        self.assertEqual((calib.width, calib.height), (1226, 370))
        self.assertAlmostEqual(calib.rig.f, 707.0912)
        self.assertAlmostEqual(calib.rig.baseline, 0.537, places=2)
        self.assertEqual(seq.timestamps.shape, (51,))
        self.assertEqual(seq.ground_truth.shape, (51, 4, 4))
        frame = seq[-1]
        self.assertEqual((frame.index, frame.left.shape, frame.left.dtype), (50, (370, 1226), np.uint8))
        self.assertEqual(frame.timestamp, seq.timestamps[50])
        self.assertEqual(sum(1 for _ in seq), 51)
        with self.assertRaises(IndexError):
            seq[51]

    def test_errors_name_the_file(self):
        root = data_root_or_skip(self)
        with self.assertRaises(cforb.InputError) as caught:
            cforb.open_kitti(os.path.join(root, "kitti"), "99")
        self.assertIn("99", str(caught.exception))
        self.assertIsInstance(caught.exception, OSError)
        self.assertIsInstance(caught.exception, ValueError)
        with self.assertRaisesRegex(ValueError, "camera must be 'gray' or 'color', got 'ir'"):
            cforb.open_kitti(os.path.join(root, "kitti"), "06", camera="ir")
        with self.assertRaisesRegex(cforb.InputError, "nowhere.txt"):
            cforb.read_kitti_trajectory("/nonexistent/nowhere.txt")

    def test_python_equals_cforb_run_and_eval_equals_cforb_eval(self):
        root, seq = self.open06()
        out = os.path.join(self.work, "run")
        run_tool("cforb_run", f"--flagfile={source_dir()}/configs/kitti.flags", f"--root={root}/kitti",
                 f"--out={out}", "--plots=false")
        cpp_rows = read_rows(os.path.join(out, "06.txt"))
        poses = track_sequence(seq)
        self.assertEqual(kitti_rows(poses), cpp_rows)  # identical to the last bit

        est_path = os.path.join(self.work, "06_python.txt")
        cforb.write_kitti_trajectory(est_path, poses)
        self.assertEqual(read_rows(est_path), cpp_rows)
        gt_path = os.path.join(root, "kitti", "poses", "06.txt")
        report = json.loads(run_tool("cforb_eval", f"--gt={gt_path}", f"--est={est_path}", "--lengths=5,10,20,30,40",
                                     "--step=1", "--json"))
        ours = cforb.kitti_metric(seq.ground_truth, poses, lengths=LENGTHS, step=1)
        self.assertEqual(ours.segments, report["segments"])
        # cforb_eval prints 10 significant digits.
        self.assertAlmostEqual(ours.t_err_percent, report["t_err_percent"], delta=1e-9 * ours.t_err_percent)
        self.assertAlmostEqual(ours.r_err_deg_per_m, report["r_err_deg_per_m"], delta=1e-9 * ours.r_err_deg_per_m)
        from_files = cforb.evaluate_kitti_files(gt_path, est_path, lengths=LENGTHS, step=1)
        self.assertEqual(from_files.t_err_percent, ours.t_err_percent)
        # docs/results.md ("Speed, third round: the RANSAC refinement"): 0.7488 % and 0.0172 deg/m for this clip and
        # configuration.
        self.assertAlmostEqual(ours.t_err_percent, 0.7488, delta=0.0005)
        self.assertAlmostEqual(ours.r_err_deg_per_m, 0.0172, delta=0.00005)
        self.assertEqual([b.key for b in ours.per_length], LENGTHS)


if __name__ == "__main__":
    unittest.main()
