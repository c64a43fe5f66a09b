vtk_module_add_module(Shrec::VTKSharpIsosurface
  CLASSES vtkSharpIsosurface)
# shrec::ffi links the Rust archive with --exclude-libs: none of its symbols
# leave this library.
vtk_module_link(Shrec::VTKSharpIsosurface PRIVATE shrec::ffi)
if (COMMAND paraview_add_server_manager_xmls)
  paraview_add_server_manager_xmls(XMLS SharpIsosurface.xml)
endif ()
