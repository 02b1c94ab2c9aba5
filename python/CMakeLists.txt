# The `cforb` Python package: the native module cforb._core (pybind11) plus cforb/__init__.py, laid out in
# ${CMAKE_BINARY_DIR}/python so that PYTHONPATH=build/python imports it straight from the build tree.
pybind11_add_module(cforb_python MODULE NO_EXTRAS
  src/module.cc
  src/convert.cc
  src/bind_options.cc
  src/bind_odometry.cc
  src/bind_data.cc
)
target_link_libraries(cforb_python PRIVATE cforb)
set(CFORB_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/cforb)
set_target_properties(cforb_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${CFORB_PYTHON_PACKAGE_DIR})
configure_file(cforb/__init__.py ${CFORB_PYTHON_PACKAGE_DIR}/__init__.py COPYONLY)

install(TARGETS cforb_python LIBRARY DESTINATION ${CFORB_PYTHON_INSTALL_DIR}/cforb)
install(FILES cforb/__init__.py DESTINATION ${CFORB_PYTHON_INSTALL_DIR}/cforb)

if(CFORB_BUILD_TESTS)
  # tests/python/run_tests.py fails when nothing was collected, so a broken discovery cannot pass silently.
  add_test(NAME python_bindings COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/run_tests.py)
  set_tests_properties(python_bindings PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CFORB_TOOLS_DIR=${CMAKE_BINARY_DIR}/tools;CFORB_SOURCE_DIR=${PROJECT_SOURCE_DIR};CFORB_TEXTURE_CACHE_DIR=${CFORB_TEXTURE_CACHE_DIR}")
endif()
