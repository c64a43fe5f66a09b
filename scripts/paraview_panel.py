"""Run inside the ParaView GUI (scripts/paraview-screenshot.sh): load the
plugin, open a CT volume and apply "Sharp Isosurface (SHREC)" so that its
property panel is what the window shows."""
import os

from paraview.simple import *  # noqa: F403

LoadPlugin(os.environ["SHREC_PLUGIN"], remote=False, ns=globals())
reader = OpenDataFile(os.environ["SHREC_VOLUME"])  # noqa: F405
reader.UpdatePipeline()
f = SharpIsosurfaceSHREC(Input=reader)  # noqa: F821
f.ComputeNormals = 1
display = Show(f)  # noqa: F405
ColorBy(display, ("POINTS", "FeatureKind"))  # noqa: F405
Hide(reader)  # noqa: F405
SetActiveSource(f)  # noqa: F405
view = GetActiveView()  # noqa: F405
view.CameraPosition = [420, -280, 380]
view.CameraFocalPoint = [100, 100, 100]
view.ResetCamera()
Render()  # noqa: F405
