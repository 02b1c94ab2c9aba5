# Tests of synth; add one cforb_add_test() per unit.
cforb_add_test(synth_world_test SOURCES synthetic_world_test.cc LIBS cforb)
cforb_add_test(synth_geometry_test SOURCES geometry_test.cc LIBS cforb)
cforb_add_test(synth_tool_test SOURCES cforb_synth_tool_test.cc LIBS cforb)
cforb_add_test(synth_texture_test SOURCES texture_test.cc LIBS cforb)
