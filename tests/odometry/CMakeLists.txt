# Tests of odometry; add one cforb_add_test() per unit.
