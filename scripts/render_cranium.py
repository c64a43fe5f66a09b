#!/usr/bin/env python3
"""Renders a mesh of Debian's InVesalius Cranium example to a PNG, headless.

    xvfb-run -a /usr/bin/python3 scripts/render_cranium.py cranium.ply cranium.png

Uses VTK's Python bindings (Debian's python3-vtk9, so run it with Debian's
/usr/bin/python3) in an off-screen window, which needs an X server: run it
under xvfb-run. scripts/render-cranium.sh installs the packages, builds,
extracts and renders.

The view is three-quarter front: the grid of Cranium.inv3 has z up (the
slices go from the jaw to the top of the head), the face towards +y and the
head holder, a curved shell, behind the head. The camera turns --azimuth
degrees from the front about z and looks --elevation degrees down.
"""

import argparse
import math
import sys

import vtk


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mesh", help="mesh to render (PLY, OBJ or STL)")
    p.add_argument("output", help="PNG to write")
    p.add_argument("--width", type=int, default=1000)
    p.add_argument("--height", type=int, default=800)
    p.add_argument("--azimuth", type=float, default=35.0,
                   help="degrees from the front (+y) about z, positive towards +x")
    p.add_argument("--elevation", type=float, default=15.0,
                   help="degrees above the horizontal plane")
    p.add_argument("--zoom", type=float, default=1.15)
    p.add_argument("--background", default="0.08,0.08,0.10",
                   help="r,g,b in 0..1 (dark by default)")
    return p.parse_args(argv)


def read_mesh(path):
    lower = path.lower()
    if lower.endswith(".ply"):
        reader = vtk.vtkPLYReader()
    elif lower.endswith(".obj"):
        reader = vtk.vtkOBJReader()
    elif lower.endswith(".stl"):
        reader = vtk.vtkSTLReader()
    else:
        sys.exit(f"render_cranium: {path}: expected a .ply, .obj or .stl mesh")
    reader.SetFileName(path)
    reader.Update()
    mesh = reader.GetOutput()
    if mesh.GetNumberOfCells() == 0:
        sys.exit(f"render_cranium: {path} holds no triangles")
    return mesh


def main(argv):
    a = parse_args(argv)
    mesh = read_mesh(a.mesh)

    # Smooth shading: per-vertex normals without splitting, so the picture
    # shows the mesh's own facets only where its geometry has them.
    normals = vtk.vtkPolyDataNormals()
    normals.SetInputData(mesh)
    normals.SplittingOff()
    normals.ConsistencyOn()
    normals.AutoOrientNormalsOff()
    normals.Update()

    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(normals.GetOutputPort())
    mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    prop.SetColor(0.84, 0.84, 0.82)
    prop.SetAmbient(0.12)
    prop.SetDiffuse(0.80)
    prop.SetSpecular(0.18)
    prop.SetSpecularPower(30.0)
    # Both sides lit alike: the scan cuts the head open at the bottom.
    actor.SetBackfaceProperty(prop)

    renderer = vtk.vtkRenderer()
    renderer.AddActor(actor)
    renderer.SetBackground(*[float(c) for c in a.background.split(",")])
    kit = vtk.vtkLightKit()
    kit.AddLightsToRenderer(renderer)

    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetMultiSamples(8)
    window.AddRenderer(renderer)
    window.SetSize(a.width, a.height)

    b = mesh.GetBounds()
    centre = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    az, el = math.radians(a.azimuth), math.radians(a.elevation)
    direction = [math.sin(az) * math.cos(el), math.cos(az) * math.cos(el), math.sin(el)]
    camera = renderer.GetActiveCamera()
    camera.SetFocalPoint(*centre)
    camera.SetPosition(*[centre[i] + 1000.0 * direction[i] for i in range(3)])
    camera.SetViewUp(0.0, 0.0, 1.0)
    camera.SetViewAngle(25.0)
    renderer.ResetCamera()
    camera.Zoom(a.zoom)
    renderer.ResetCameraClippingRange()
    window.Render()

    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.ReadFrontBufferOff()
    grab.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(a.output)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    print(f"{mesh.GetNumberOfPoints()} vertices, {mesh.GetNumberOfCells()} triangles -> {a.output}")


if __name__ == "__main__":
    main(sys.argv[1:])
