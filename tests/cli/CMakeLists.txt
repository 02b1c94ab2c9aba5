# Tests of cli; add one cforb_add_test() per unit.
