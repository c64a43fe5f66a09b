paraview_add_plugin(SharpIsosurface
  VERSION "0.1"
  MODULES Shrec::VTKSharpIsosurface
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/../SharpIsosurface/vtk.module")
