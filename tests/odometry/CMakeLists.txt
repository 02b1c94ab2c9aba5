# Tests of odometry; add one cforb_add_test() per unit.
# reliability: hard images (black, saturated, textureless, noise, exposure jump, fast motion) in-process.
cforb_add_test(hard_images_test SOURCES hard_images_test.cc LIBS cforb)
# pipeline: StereoOdometry accuracy (KITTI 06 clip, synthetic street), lost frames, determinism, option checks.
cforb_add_test(stereo_odometry_test SOURCES stereo_odometry_test.cc LIBS cforb)
