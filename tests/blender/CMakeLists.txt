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

# The modal path: Blender with its UI under Xvfb, Esc sent by xdotool.
find_program(SHREC_XDOTOOL xdotool)
find_program(SHREC_XVFB_RUN xvfb-run)
if (SHREC_XVFB_RUN AND SHREC_XDOTOOL AND DEFINED ENV{SHREC_CGAL_MESHES})
  add_test(NAME blender_modal_cancel
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/modal_cancel.sh" "${SHREC_BLENDER_ZIP}"
            "$ENV{SHREC_CGAL_MESHES}/fandisk.off" "${CMAKE_CURRENT_BINARY_DIR}/modal")
  set_tests_properties(blender_modal_cancel PROPERTIES TIMEOUT 300)
else ()
  message(WARNING "xvfb-run, xdotool or SHREC_CGAL_MESHES missing: the add-on's modal test is not run")
endif ()
