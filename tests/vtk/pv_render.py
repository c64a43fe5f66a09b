"""pvpython under xvfb-run: the filter's output rendered to a PNG, which must
show a surface (more than the background's colours), coloured by FeatureKind.
usage: xvfb-run -a pvpython pv_render.py PLUGIN.so VOLUME.nrrd OUT.png"""
import os
import sys

from paraview.simple import *  # noqa: F403 - as a pvpython user does
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

plugin, volume, png = sys.argv[1:4]
LoadPlugin(plugin, remote=False, ns=globals())
reader = OpenDataFile(volume)  # noqa: F405
reader.UpdatePipeline()
f = SharpIsosurfaceSHREC(Input=reader)  # noqa: F821 - made by LoadPlugin
f.ComputeNormals = 1
view = GetActiveViewOrCreate("RenderView")  # noqa: F405
display = Show(f, view)  # noqa: F405
ColorBy(display, ("POINTS", "FeatureKind"))  # noqa: F405
view.ResetCamera()
view.CameraPosition = [400, -300, 350]
view.CameraFocalPoint = [100, 100, 100]
view.ResetCamera()
Render(view)  # noqa: F405
SaveScreenshot(png, view, ImageResolution=[640, 480])  # noqa: F405
r = vtkPNGReader()
r.SetFileName(png)
r.Update()
pixels = vtk_to_numpy(r.GetOutput().GetPointData().GetScalars())
colours = len({tuple(p) for p in pixels[:, :3].tolist()})
print(f"{png}: {r.GetOutput().GetDimensions()[:2]} pixels, {colours} colours", flush=True)
# Leave without the render window's teardown: under Xvfb it fails in
# glXMakeCurrent after the image is saved (GLXBadContext), which is the X
# server's, not the filter's.
os._exit(0 if colours > 50 else 1)
