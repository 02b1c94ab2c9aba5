# Tests of solvers; add one cforb_add_test() per unit.
