# Times VTK's vtkFlyingEdges3D on a raw little-endian float32 volume, for
# `shrec bench`. Run by /usr/bin/python3 (ParaView's VTK):
#   python3 -c "$SCRIPT" RAW NX NY NZ SX SY SZ ISO RUNS THREADS
# Prints one JSON line: {"median_seconds": s, "triangles": n}.
import json
import statistics
import sys
import time

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkSMPTools
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkFiltersCore import vtkFlyingEdges3D

raw = sys.argv[1]
nx, ny, nz = (int(v) for v in sys.argv[2:5])
sx, sy, sz = (float(v) for v in sys.argv[5:8])
iso = float(sys.argv[8])
runs = int(sys.argv[9])
threads = int(sys.argv[10])

# Debian's ParaView VTK starts on the Sequential backend; shrec runs on
# `threads` workers, so Flying Edges gets as many.
if threads > 1 and not vtkSMPTools.SetBackend("STDThread"):
    sys.exit("VTK has no STDThread SMP backend")
vtkSMPTools.Initialize(threads)
values = np.fromfile(raw, dtype="<f4")
if values.size != nx * ny * nz:
    sys.exit(f"{raw}: {values.size} samples, expected {nx * ny * nz}")
image = vtkImageData()
image.SetDimensions(nx, ny, nz)
image.SetSpacing(sx, sy, sz)
array = numpy_to_vtk(values, deep=0)
array.SetName("scalars")
image.GetPointData().SetScalars(array)

fe = vtkFlyingEdges3D()
fe.SetInputData(image)
fe.SetValue(0, iso)
fe.ComputeNormalsOff()
fe.ComputeGradientsOff()
fe.ComputeScalarsOff()
times = []
for _ in range(runs):
    fe.Modified()
    t = time.perf_counter()
    fe.Update()
    times.append(time.perf_counter() - t)
triangles = fe.GetOutput().GetNumberOfCells()
print(json.dumps({"median_seconds": statistics.median(times), "triangles": triangles,
                  "backend": vtkSMPTools.GetBackend(),
                  "threads": vtkSMPTools.GetEstimatedNumberOfThreads()}))
