# Tests of io; add one cforb_add_test() per unit.
