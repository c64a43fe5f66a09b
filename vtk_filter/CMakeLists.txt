# The VTK filter vtkSharpIsosurface, its Python wrapping (package shrec_vtk,
# for /usr/bin/python3 and pvpython) and the ParaView plugin, all against
# the VTK inside ParaView 5.11 (see ../shared/spec/hosts.md).
include(GNUInstallDirs)
set(BUILD_SHARED_LIBS ON)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")

# The plugin builds the module (and the server-manager XML beside it).
paraview_plugin_scan(
  PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/plugin/paraview.plugin"
  PROVIDES_PLUGINS shrec_plugins
  ENABLE_BY_DEFAULT ON)
paraview_plugin_build(
  RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "paraview-plugins"
  PLUGINS ${shrec_plugins}
  TARGET shrec_paraview_plugins)

# The same module wrapped for Python.
vtk_module_wrap_python(
  MODULES Shrec::VTKSharpIsosurface
  TARGET shrec_vtk_python
  PYTHON_PACKAGE shrec_vtk
  MODULE_DESTINATION "python"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  INSTALL_HEADERS OFF
  BUILD_STATIC OFF)
file(GENERATE
  OUTPUT "${CMAKE_BINARY_DIR}/python/shrec_vtk/__init__.py"
  INPUT "${CMAKE_CURRENT_SOURCE_DIR}/python/shrec_vtk/__init__.py")
set(SHREC_VTK_PYTHONPATH "${CMAKE_BINARY_DIR}/python" PARENT_SCOPE)
set(SHREC_PARAVIEW_PLUGIN_DIR "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/paraview-plugins/SharpIsosurface" PARENT_SCOPE)
