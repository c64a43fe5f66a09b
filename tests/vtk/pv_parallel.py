"""pvbatch, serial or under mpiexec: the ParaView plugin on a NRRD volume,
each rank extracting its slab with ghost layers; the pieces fetched to rank
0 are compared with a serial run's record (triangle count, total area, no
triangle twice).

usage: [mpiexec -n N] pvbatch pv_parallel.py PLUGIN.so VOLUME.nrrd OUT.json [SERIAL.json]
       [--contour]   (also time ParaView's Contour filter on the same volume)"""
import json
import sys
import time

import numpy as np
from paraview import servermanager
from paraview.simple import *  # noqa: F403 - as a pvbatch user does
from vtkmodules.util.numpy_support import vtk_to_numpy

args = [a for a in sys.argv[1:] if not a.startswith("--")]
plugin, volume, out = args[0], args[1], args[2]
reference = args[3] if len(args) > 3 else None
with_contour = "--contour" in sys.argv
LoadPlugin(plugin, remote=False, ns=globals())
ranks = servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions()

iso = None
for line in open(volume, "rb").read(4096).split(b"\n\n")[0].decode().splitlines():
    if line.startswith("shrec_isovalue:="):
        iso = float(line.split(":=")[1])
reader = OpenDataFile(volume)  # noqa: F405
reader.UpdatePipeline()
f = SharpIsosurfaceSHREC(Input=reader)  # noqa: F821 - made by LoadPlugin
f.Isovalue = iso
t = time.perf_counter()
f.UpdatePipeline()
seconds = time.perf_counter() - t
mesh = servermanager.Fetch(f)
points = vtk_to_numpy(mesh.GetPoints().GetData()).astype(np.float64)
cells = vtk_to_numpy(mesh.GetPolys().GetConnectivityArray()).reshape(-1, 3)
p = points[cells]
area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
# A triangle twice (on a seam, from two ranks) has the same three corners.
keys = {tuple(sorted(map(tuple, t))) for t in p.tolist()}
record = {"ranks": ranks, "triangles": int(len(cells)), "area": float(area),
          "duplicates": int(len(cells) - len(keys)), "seconds": seconds}
if with_contour:
    # ParaView's own Contour filter, timed the same way on the same reader.
    c = Contour(Input=reader, ContourBy=["POINTS", reader.PointData.keys()[0]], Isosurfaces=[iso])  # noqa: F405
    t = time.perf_counter()
    c.UpdatePipeline()
    record["contour_seconds"] = time.perf_counter() - t
    record["contour_triangles"] = servermanager.Fetch(c).GetNumberOfCells()
print(json.dumps(record))
with open(out, "w") as fh:
    json.dump(record, fh)
failures = []
if record["duplicates"]:
    failures.append(f"{record['duplicates']} triangles appear twice")
if reference:
    ref = json.load(open(reference))
    if record["triangles"] != ref["triangles"]:
        failures.append(f"{record['triangles']} triangles on {ranks} ranks, {ref['triangles']} serial")
    if abs(record["area"] - ref["area"]) > 1e-6 * ref["area"]:
        failures.append(f"area {record['area']} on {ranks} ranks, {ref['area']} serial")
for m in failures:
    print("FAIL:", m)
if failures:
    # Ending the script early would leave the other ranks in MPI calls;
    # only a failure takes that path.
    raise SystemExit(1)
