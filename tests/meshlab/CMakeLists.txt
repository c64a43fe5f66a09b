# The MeshLab plugin through meshlabserver in the private prefix.
find_program(SHREC_XVFB_RUN xvfb-run REQUIRED)
add_test(NAME meshlab_plugin
  COMMAND ${CMAKE_COMMAND} -E env SHREC_FFI_DATA=${CMAKE_BINARY_DIR}/tests/ffi/data
          SHREC_MESHLAB_PREFIX=${SHREC_MESHLAB_PREFIX} SHREC_CLI=${SHREC_CLI}
          PYTHONDONTWRITEBYTECODE=1
          ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/test_meshlab.py")
set_tests_properties(meshlab_plugin PROPERTIES FIXTURES_REQUIRED ffi_data TIMEOUT 900)
