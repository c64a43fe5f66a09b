"""vtkSharpIsosurface from VTK's Python (Debian's /usr/bin/python3 with
ParaView's VTK), on volumes read by VTK's own NRRD reader, against what the
command line made of the same files (tests/ffi/make_data.sh)."""

import json
import os
from pathlib import Path

from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkIOImage import vtkNrrdReader

from shrec_vtk import vtkSharpIsosurface

DATA = Path(os.environ["SHREC_FFI_DATA"])


def read(name):
    r = vtkNrrdReader()
    r.SetFileName(str(DATA / name))
    r.Update()
    return r


def header_isovalue(name):
    for line in (DATA / name).read_bytes().split(b"\n\n")[0].decode().splitlines():
        if line.startswith("shrec_isovalue:="):
            return float(line.split(":=")[1])
    raise KeyError(name)


def cli_triangles(name):
    return json.loads((DATA / name).read_text())["triangles"]


def test_ct_volume_with_reliable_gradients():
    reader = read("flange-ct.nrrd")
    f = vtkSharpIsosurface()
    f.SetInputConnection(reader.GetOutputPort())
    f.SetIsoValue(header_isovalue("flange-ct.nrrd"))
    f.SetGradientSource(vtkSharpIsosurface.RELIABLE)
    f.Update()
    out = f.GetOutput()
    print(f"VTK filter: {out.GetNumberOfCells()} triangles; command line: "
          f"{cli_triangles('flange-ct-cli.json')}")
    assert out.GetNumberOfCells() == cli_triangles("flange-ct-cli.json")
    kinds = out.GetPointData().GetArray("FeatureKind")
    assert kinds is not None and kinds.GetNumberOfTuples() == out.GetNumberOfPoints()
    assert kinds.GetRange() == (0.0, 2.0) or kinds.GetRange()[1] >= 1.0


def test_exact_gradients_from_a_vector_array():
    scalars = read("twocubes.nrrd").GetOutput()
    gradients = read("twocubes-grad.nrrd").GetOutput()
    g = gradients.GetPointData().GetScalars()
    assert g.GetNumberOfComponents() == 3
    g.SetName("gradient")
    scalars.GetPointData().AddArray(g)
    f = vtkSharpIsosurface()
    f.SetInputData(scalars)
    f.SetInputArrayToProcess(1, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "gradient")
    f.SetIsoValue(header_isovalue("twocubes.nrrd"))
    f.SetGradientSource(vtkSharpIsosurface.INPUT_ARRAY)
    f.ComputeNormalsOn()
    f.Update()
    out = f.GetOutput()
    assert out.GetNumberOfCells() == cli_triangles("twocubes-cli.json")
    kinds = out.GetPointData().GetArray("FeatureKind")
    corners = sum(1 for i in range(kinds.GetNumberOfTuples()) if kinds.GetValue(i) == 2)
    assert corners == 20
    assert out.GetCellData().GetNormals().GetNumberOfTuples() == out.GetNumberOfCells()


def test_errors_go_through_vtk_error_reporting():
    from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow

    reader = read("flange-ct.nrrd")
    f = vtkSharpIsosurface()
    f.SetInputConnection(reader.GetOutputPort())
    f.SetIsoValue(1e9)

    window = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(window)
    f.Update()
    text = window.GetOutput()
    assert "outside the data range" in text, text
    assert f.GetOutput().GetNumberOfCells() == 0
    # The input array is asked for but absent: a clear message.
    f.SetIsoValue(header_isovalue("flange-ct.nrrd"))
    f.SetGradientSource(vtkSharpIsosurface.INPUT_ARRAY)
    f.Modified()
    f.Update()
    assert "no 3-component point array of gradients" in window.GetOutput()


def test_progress_and_abort():
    from vtkmodules.vtkCommonCore import vtkCommand

    reader = read("flange-ct.nrrd")
    f = vtkSharpIsosurface()
    f.SetInputConnection(reader.GetOutputPort())
    f.SetIsoValue(header_isovalue("flange-ct.nrrd"))
    seen = []

    def on_progress(obj, event):
        seen.append(obj.GetProgress())
        if len(seen) == 3:
            obj.SetAbortExecute(1)

    f.AddObserver(vtkCommand.ProgressEvent, on_progress)
    f.Update()
    assert len(seen) >= 3 and f.GetOutput().GetNumberOfCells() == 0


def image(values, name="density"):
    """A vtkImageData of values[z, y, x] as a point array."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    values = np.ascontiguousarray(values)
    img = vtkImageData()
    img.SetDimensions(values.shape[2], values.shape[1], values.shape[0])
    comps = 1 if values.ndim == 3 else values.shape[3]
    array = numpy_to_vtk(values.reshape(-1, comps) if comps > 1 else values.ravel(), deep=1)
    array.SetName(name)
    img.GetPointData().SetScalars(array)
    return img


def errors_of(f):
    """Runs f; returns what it wrote to VTK's output window."""
    from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow

    window = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(window)
    f.Modified()
    f.Update()
    return window.GetOutput()


def ball(n=12):
    import numpy as np

    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32)
    c = (n - 1) / 2
    return np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2) - n / 4


def test_bad_images_are_refused_with_their_message():
    import numpy as np

    f = vtkSharpIsosurface()
    f.SetIsoValue(0.0)
    # A constant volume: the isovalue at the constant has no surface.
    f.SetInputData(image(np.full((8, 8, 8), 3.0, np.float32)))
    f.SetIsoValue(3.0)
    text = errors_of(f)
    assert "Sharp Isosurface: the isosurface at isovalue 3 is empty (no active cube)" in text, text
    assert f.GetOutput().GetNumberOfCells() == 0
    # A NaN sample, named by its vertex.
    v = ball()
    v[4, 3, 2] = np.nan
    f.SetInputData(image(v))
    f.SetIsoValue(0.0)
    text = errors_of(f)
    assert ("Sharp Isosurface: scalar value at vertex (2, 3, 4) is NaN; "
            "every scalar must be finite") in text, text
    assert f.GetOutput().GetNumberOfCells() == 0
    # A 3-component array given as the scalars.
    f.SetInputData(image(np.zeros((8, 8, 8, 3), np.float32), "velocity"))
    text = errors_of(f)
    assert 'Array "velocity" has 3 components; Sharp Isosurface contours a scalar array.' in text, text
    # No point data at all.
    from vtkmodules.vtkCommonDataModel import vtkImageData

    empty = vtkImageData()
    empty.SetDimensions(8, 8, 8)
    f.SetInputData(empty)
    text = errors_of(f)
    assert ("No point scalars to contour: choose a point data array "
            "(SetInputArrayToProcess(0, ...)).") in text, text
    # A grid one sample thick.
    f.SetInputData(image(ball()[:1]))
    text = errors_of(f)
    assert "Sharp Isosurface: grid has 1 vertices along z; at least 2 are needed" in text, text
    # Zero spacing.
    img = image(ball())
    img.SetSpacing(1.0, 0.0, 1.0)
    f.SetInputData(img)
    text = errors_of(f)
    assert ("Sharp Isosurface: spacing along y is 0; "
            "it must be a positive finite number") in text, text
    # And a good image afterwards gives its mesh.
    f.SetInputData(image(ball()))
    assert "ERROR" not in errors_of(f)
    assert f.GetOutput().GetNumberOfCells() > 100
