# Tests of features; add one cforb_add_test() per unit.
cforb_add_test(features_freak_test SOURCES freak_test.cc LIBS cforb)
# Its reference FREAK must round like freak.cc, also under CFORB_NATIVE.
set_source_files_properties(freak_test.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
cforb_add_test(features_bucketing_test SOURCES bucketing_test.cc LIBS cforb)
cforb_add_test(features_feature_extractor_test SOURCES feature_extractor_test.cc LIBS cforb)
cforb_add_test(features_stereo_matcher_test SOURCES stereo_matcher_test.cc LIBS cforb)
cforb_add_test(features_frontend_options_test SOURCES frontend_options_test.cc LIBS cforb)
cforb_add_test(features_frontend_kitti_test SOURCES frontend_kitti_test.cc LIBS cforb)
cforb_add_test(features_frontend_synth_test SOURCES frontend_synth_test.cc LIBS cforb)
# Not a test: the option sweeps quoted in docs/frontend.md.
add_executable(features_frontend_sweep frontend_sweep.cc)
target_link_libraries(features_frontend_sweep PRIVATE cforb)
cforb_add_test(features_fast9_test SOURCES fast9_test.cc LIBS cforb)
cforb_add_test(features_orb_corners_test SOURCES orb_corners_test.cc LIBS cforb)
cforb_add_test(features_worker_test SOURCES worker_test.cc LIBS cforb)
cforb_add_test(features_descriptor_distance_test SOURCES descriptor_distance_test.cc LIBS cforb)
cforb_add_test(features_circular_matcher_test SOURCES circular_matcher_test.cc LIBS cforb)
