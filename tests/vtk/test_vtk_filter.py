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
