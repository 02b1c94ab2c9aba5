# Tests of features; add one cforb_add_test() per unit.
