"""StereoRig and the options structs: defaults equal to C++, attribute access, check() raising the C++ message."""
import copy
import unittest

import cforb


class OptionsTest(unittest.TestCase):
    def test_defaults_are_the_cpp_ones(self):
        o = cforb.StereoOdometryOptions()
        # The values written in the C++ headers (stereo_odometry.h, feature_extractor.h, ceres_ransac.h, ...).
        self.assertEqual(o.solver, cforb.SolverKind.ceres)
        self.assertEqual(o.window_size, 0)
        self.assertEqual(o.min_correspondences, 12)
        self.assertEqual(o.min_inliers, 8)
        self.assertEqual(o.max_translation_m, 4.0)
        self.assertEqual(o.max_rotation_deg, 20.0)
        self.assertTrue(o.use_motion_prior)
        self.assertEqual(o.frontend.extractor.orb_features, 0)
        self.assertEqual(o.frontend.extractor.bucketing.cell_size, 50)
        self.assertEqual(o.frontend.extractor.bucketing.max_per_cell, 16)
        self.assertEqual(o.frontend.extractor.descriptor, cforb.DescriptorType.freak)
        self.assertAlmostEqual(o.frontend.extractor.freak.pattern_scale, 22.0)
        self.assertEqual(o.frontend.stereo.max_disparity, 150.0)
        self.assertEqual(o.frontend.circular.ratio, 0.8)
        self.assertEqual(o.frontend.cascade_coarse_threshold, 48)
        self.assertEqual(o.frontend.right_max_per_cell, 32)
        self.assertEqual(o.ceres.ransac_iterations, 200)
        self.assertEqual(o.ceres.confidence, 0.999)
        self.assertEqual(o.ceres.inlier_threshold_px2, 16.0)
        self.assertEqual(o.ceres.hypothesis, cforb.CeresHypothesis.closed_form)
        self.assertFalse(o.ceres.refine_points)
        self.assertFalse(o.ceres.use_ceres)
        self.assertEqual(o.gauss_newton.confidence, 1.0)
        self.assertEqual(o.gauss_newton.refine_max_iterations, 50)
        self.assertEqual(o.window.window_size, 5)
        self.assertTrue(o.disparity_offset.estimate)
        self.assertEqual(o.disparity_offset.min_inliers, 30)
        self.assertEqual(cforb.KittiMetricOptions().lengths, [100, 200, 300, 400, 500, 600, 700, 800])
        self.assertEqual(cforb.SynthOptions().frames, 200)

    def test_nested_attributes_write_through(self):
        o = cforb.StereoOdometryOptions()
        o.frontend.extractor.orb_features = 1234
        o.ceres.seed = 7
        self.assertEqual(o.frontend.extractor.orb_features, 1234)
        self.assertEqual(o.ceres.seed, 7)
        self.assertEqual(o.to_dict()["frontend"]["extractor"]["orb_features"], 1234)

    def test_keywords_copies_and_equality(self):
        o = cforb.StereoOdometryOptions(window_size=5, solver="gn")
        self.assertEqual(o.window_size, 5)
        self.assertEqual(o.solver, cforb.SolverKind.gn)
        c = copy.deepcopy(o)
        c.frontend.stereo.ratio = 0.9
        self.assertEqual(o.frontend.stereo.ratio, 1.0)
        self.assertNotEqual(c, o)
        self.assertEqual(copy.copy(o), o)
        self.assertIn("window_size=5", repr(o))
        with self.assertRaisesRegex(TypeError, "unexpected keyword argument 'windowsize'"):
            cforb.StereoOdometryOptions(windowsize=5)
        with self.assertRaises(AttributeError):
            o.windowsize = 5
        with self.assertRaisesRegex(TypeError, "^StereoOdometryOptions.frontend: cannot take a value of type int$"):
            cforb.StereoOdometryOptions(frontend=5)

    def test_enums_from_strings(self):
        o = cforb.StereoOdometryOptions()
        o.frontend.extractor.detector = "brisk"
        self.assertEqual(o.frontend.extractor.detector, cforb.DetectorType.brisk)
        with self.assertRaisesRegex(ValueError, "SolverKind must be one of gn, ceres, got 'lm'"):
            o.solver = cforb.SolverKind("lm")
        with self.assertRaises(TypeError):
            o.solver = "lm"

    def test_check_raises_the_cpp_message(self):
        cforb.StereoOdometryOptions().check()
        with self.assertRaises(ValueError) as caught:
            cforb.StereoOdometryOptions(window_size=1).check()
        self.assertEqual(str(caught.exception), "StereoOdometryOptions.window_size must be 0 (off) or >= 2, got 1")
        with self.assertRaises(ValueError) as caught:
            cforb.CeresRansacOptions(ransac_iterations=0).check()
        self.assertEqual(str(caught.exception), "CeresRansacOptions: ransac_iterations must be >= 1")
        bad = cforb.StereoOdometryOptions()
        bad.gauss_newton.min_inliers = 2
        with self.assertRaisesRegex(ValueError, "^GaussNewtonRansacOptions: min_inliers must be >= 3$"):
            bad.check()

    def test_rig(self):
        rig = cforb.StereoRig(718.856, 607.1928, 185.2157, 0.537)
        self.assertEqual((rig.f, rig.cu, rig.cv, rig.baseline), (718.856, 607.1928, 185.2157, 0.537))
        self.assertEqual(cforb.StereoRig(f=718.856, cu=607.1928, cv=185.2157, baseline=0.537), rig)
        self.assertTrue(rig.is_valid())
        rig.check()
        with self.assertRaises(ValueError) as caught:
            cforb.StereoRig().check()
        self.assertEqual(str(caught.exception), "StereoRig: f and baseline must be finite and > 0")
        with self.assertRaisesRegex(ValueError, "the stereo rig needs f > 0"):
            cforb.StereoOdometry(cforb.StereoOdometryOptions(), cforb.StereoRig())
        with self.assertRaisesRegex(ValueError, "window_size"):
            cforb.StereoOdometry(cforb.StereoOdometryOptions(window_size=1), rig)

    def test_docstrings(self):
        for name in ["StereoOdometry", "StereoFrontend", "CeresRansac", "GaussNewtonRansac", "SlidingWindowBA",
                     "StereoRig", "StereoOdometryOptions", "open_kitti", "synthetic", "kitti_metric",
                     "read_kitti_trajectory", "Correspondences"]:
            self.assertTrue(getattr(cforb, name).__doc__, name)
        self.assertIn("uint8", cforb.StereoOdometry.track.__doc__)


if __name__ == "__main__":
    unittest.main()
