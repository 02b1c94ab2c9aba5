# Tests of eval; add one cforb_add_test() per unit.
