# Tests of io; add one cforb_add_test() per unit.
cforb_add_test(io_parsers_test SOURCES parsers_test.cc LIBS cforb)
cforb_add_test(io_sequence_test SOURCES sequence_test.cc LIBS cforb)
cforb_add_test(io_euroc_test SOURCES euroc_test.cc LIBS cforb)
cforb_add_test(io_rectification_test SOURCES rectification_test.cc LIBS cforb)
cforb_add_test(io_stereo_folder_test SOURCES stereo_folder_test.cc LIBS cforb)
cforb_add_test(io_euroc_end_to_end_test SOURCES euroc_end_to_end_test.cc LIBS cforb)
cforb_add_test(io_text_file_test SOURCES text_file_test.cc LIBS cforb)
