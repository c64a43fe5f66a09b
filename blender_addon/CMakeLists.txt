# The installable add-on zip, with the shrec library inside it.
set(SHREC_BLENDER_ZIP "${CMAKE_BINARY_DIR}/blender/shrec_blender.zip" PARENT_SCOPE)
file(GLOB addon_sources "${CMAKE_CURRENT_SOURCE_DIR}/shrec_blender/*.py")
add_custom_command(
  OUTPUT "${CMAKE_BINARY_DIR}/blender/shrec_blender.zip"
  COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/build_zip.py" "${SHREC_FFI_SHARED}"
          "${CMAKE_BINARY_DIR}/blender/shrec_blender.zip"
  DEPENDS ${addon_sources} "${CMAKE_CURRENT_SOURCE_DIR}/build_zip.py"
          "${CMAKE_SOURCE_DIR}/rust_core/shrec-ffi/python/shrec_ffi.py" shrec_rust
  COMMENT "Blender add-on zip")
add_custom_target(shrec_blender_zip ALL DEPENDS "${CMAKE_BINARY_DIR}/blender/shrec_blender.zip")
