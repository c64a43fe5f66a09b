"""pvpython: load the ParaView plugin, apply "Sharp Isosurface (SHREC)" to a
NRRD file opened by ParaView's own reader, and compare with the command
line. usage: pvpython pv_plugin.py PLUGIN.so DATA-DIR"""
import json
import sys
from pathlib import Path

from paraview import servermanager
from paraview.simple import *  # noqa: F403 - as a pvpython user does

plugin, data = sys.argv[1], Path(sys.argv[2])
LoadPlugin(plugin, remote=False, ns=globals())
failures = []


def check(cond, message):
    print(("ok: " if cond else "FAIL: ") + message)
    if not cond:
        failures.append(message)


def isovalue_of(path):
    for line in path.read_bytes().split(b"\n\n")[0].decode().splitlines():
        if line.startswith("shrec_isovalue:="):
            return float(line.split(":=")[1])


volume = data / "flange-ct.nrrd"
reader = OpenDataFile(str(volume))
reader.UpdatePipeline()  # Apply on the reader, as in the GUI
f = SharpIsosurfaceSHREC(Input=reader)  # noqa: F821 - made by LoadPlugin
lo, hi = reader.PointData[0].GetRange()
check(abs(f.Isovalue - (lo + hi) / 2) < 1e-9 * max(1.0, abs(hi)),
      f"default isovalue {f.Isovalue} is the middle of [{lo}, {hi}]")
check(f.Method == "SHREC", f"default method {f.Method}")
check(f.GradientSource == "Reliable", f"default gradients {f.GradientSource}")
f.Isovalue = isovalue_of(volume)
f.UpdatePipeline()
mesh = servermanager.Fetch(f)
expected = json.loads((data / "flange-ct-cli.json").read_text())["triangles"]
print(f"ParaView plugin: {mesh.GetNumberOfCells()} triangles; command line: {expected}")
check(mesh.GetNumberOfCells() == expected, "triangle count equals the command line's")
check(mesh.GetPointData().GetArray("FeatureKind") is not None, "FeatureKind point array")
# The same filter as a plain VTK class, from pvpython's Python.
from shrec_vtk import vtkSharpIsosurface  # noqa: E402

direct = vtkSharpIsosurface()
direct.SetInputData(servermanager.Fetch(reader))
direct.SetIsoValue(isovalue_of(volume))
direct.Update()
check(direct.GetOutput().GetNumberOfCells() == expected,
      "shrec_vtk imported in pvpython gives the same triangles")

# Bad input through the proxy: the core's message in ParaView's output
# window (the Output Messages panel in the GUI), and an empty output.
from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow  # noqa: E402

window = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(window)
f.Isovalue = 1e9
f.UpdatePipeline()
text = window.GetOutput()
print(text)
check(f"Sharp Isosurface: isovalue 1000000000 is outside the data range [{lo:g}, {hi:g}]: "
      "the isosurface is empty" in text, "an isovalue above the range is reported with its range")
check(servermanager.Fetch(f).GetNumberOfCells() == 0, "and the output is empty")
f.Isovalue = isovalue_of(volume)
f.GradientSource = "Input array"
f.UpdatePipeline()
text = window.GetOutput()
check("Gradient source is the input array, but there is no 3-component point" in text,
      "asking for an input gradient array that is not there is reported")
f.GradientSource = "Reliable"
f.UpdatePipeline()
check(servermanager.Fetch(f).GetNumberOfCells() == expected, "a good request afterwards works")
sys.exit(1 if failures else 0)
