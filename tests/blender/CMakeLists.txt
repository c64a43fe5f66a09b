# The Blender add-on, installed from its zip into a private user folder and
# run headless on a .vdb, NRRD and raw scans and a CAD mesh.
find_program(SHREC_BLENDER blender REQUIRED)
set(user "${CMAKE_CURRENT_BINARY_DIR}/user")
add_test(NAME blender_addon
  COMMAND ${CMAKE_COMMAND} -E env BLENDER_USER_SCRIPTS=${user}/scripts
          BLENDER_USER_CONFIG=${user}/config PYTHONDONTWRITEBYTECODE=1
          ${SHREC_BLENDER} -b --factory-startup --python-exit-code 1
          --python "${CMAKE_CURRENT_SOURCE_DIR}/test_addon.py" --
          "${SHREC_BLENDER_ZIP}" "${CMAKE_BINARY_DIR}/tests/ffi/data" "${SHREC_CLI}")
set_tests_properties(blender_addon PROPERTIES FIXTURES_REQUIRED ffi_data TIMEOUT 600)
