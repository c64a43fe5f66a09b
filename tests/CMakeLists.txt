add_subdirectory(ffi)
if (SHREC_BUILD_VTK)
  add_subdirectory(vtk)
endif ()
