# Tests of synth; add one cforb_add_test() per unit.
