"""shrec for VTK: vtkSharpIsosurface, the sharp isosurface filter (SHREC).

    from shrec_vtk import vtkSharpIsosurface
"""
# The base classes' Python modules first, so the wrapped class finds them.
import vtkmodules.vtkCommonCore  # noqa: F401
import vtkmodules.vtkCommonDataModel  # noqa: F401
import vtkmodules.vtkCommonExecutionModel  # noqa: F401

from .ShrecSharpIsosurface import vtkSharpIsosurface  # noqa: F401
