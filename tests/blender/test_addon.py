"""Blender (blender -b --factory-startup --python-exit-code 1 --python
test_addon.py -- ZIP DATA-DIR SHREC-CLI): install the add-on
zip into the temporary user scripts folder, enable it, run each operator on
generated inputs and compare with the command line on the same inputs."""
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import addon_utils
import bpy
import numpy as np

args = sys.argv[sys.argv.index("--") + 1:]
zip_path, data, cli = Path(args[0]), Path(args[1]), args[2]
# fandisk from libcgal-demo (scripts/cgal-meshes.sh) when the tests have it.
cad = Path(os.environ.get("SHREC_CGAL_MESHES", "/nonexistent")) / "fandisk.off"
cad = cad if cad.is_file() else None
tmp = Path(tempfile.mkdtemp(prefix="shrec-blender-"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ffi"))
from nrrd_min import read_nrrd  # noqa: E402

failures = []


def check(cond, message):
    print(("ok: " if cond else "FAIL: ") + message, flush=True)
    if not cond:
        failures.append(message)


def cli_triangles(*command):
    stats = tmp / "cli.json"
    subprocess.run([cli, *command, "--stats-json", str(stats)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    s = json.loads(stats.read_text())
    return s["extraction"]["triangles"] if "extraction" in s else s["triangles"]


def triangles_of(obj):
    return len(obj.data.polygons)


def sharp_edges(obj):
    me = obj.data
    flags = np.zeros(len(me.edges), dtype=bool)
    me.edges.foreach_get("use_edge_sharp", flags)
    kinds = np.zeros(len(me.vertices), dtype=np.int32)
    me.attributes["FeatureKind"].data.foreach_get("value", kinds)
    ends = np.zeros(2 * len(me.edges), dtype=np.int32)
    me.edges.foreach_get("vertices", ends)
    ends = ends.reshape(-1, 2)[flags]
    return int(flags.sum()), bool((kinds[ends] > 0).all()), int((kinds == 2).sum())


bpy.ops.preferences.addon_install(filepath=str(zip_path), overwrite=True)
addon_utils.enable("shrec_blender", default_set=True)
check(hasattr(bpy.types, "OBJECT_OT_shrec_remesh"), "add-on installed from the zip and enabled")

# 1. A Volume object from a .vdb written with pyopenvdb (TwoCubes, 2-unit voxels).
import pyopenvdb as vdb  # noqa: E402

values, spacing, header = read_nrrd(data / "small.nrrd")
iso = float(header["shrec_isovalue"])
grid = vdb.FloatGrid(background=-12345.0)  # not a sample value: every voxel stays active
grid.copyFromArray(np.ascontiguousarray(values.transpose(2, 1, 0)).astype(np.float32))
grid.name = "density"
grid.transform = vdb.createLinearTransform(voxelSize=spacing[0])
vdb.write(str(tmp / "twocubes.vdb"), grids=[grid])
bpy.ops.object.volume_import(filepath=str(tmp / "twocubes.vdb"))
volume_object = bpy.context.active_object
r = bpy.ops.object.shrec_volume_to_mesh(use_default_isovalue=False, isovalue=iso)
obj = bpy.context.active_object
expected = cli_triangles("extract", str(data / "small.nrrd"), "--iso", str(iso), "-o",
                         str(tmp / "vdb-cli.ply"))
check(r == {"FINISHED"} and obj is not volume_object and obj.type == "MESH",
      "Volume to Sharp Mesh made a mesh object")
check(triangles_of(obj) == expected,
      f"volume: {triangles_of(obj)} triangles, command line {expected}")
n_sharp, ends_ok, corners = sharp_edges(obj)
check(n_sharp > 100 and ends_ok and corners == 20,
      f"volume: {n_sharp} sharp edges between feature vertices, {corners} corners")
check(obj.data.use_auto_smooth, "Auto Smooth on, so the marked edges shade crisp")

# 2. File > Import > Scan as Sharp Mesh: a NRRD, then the same samples raw.
expected = json.loads((data / "flange-ct-cli.json").read_text())["triangles"]
r = bpy.ops.import_scene.shrec_scan(filepath=str(data / "flange-ct.nrrd"))
obj = bpy.context.active_object
check(r == {"FINISHED"} and triangles_of(obj) == expected,
      f"NRRD import: {triangles_of(obj)} triangles, command line {expected}")
ct, ct_spacing, ct_header = read_nrrd(data / "flange-ct.nrrd")
raw = tmp / "flange-ct.raw"
ct.astype("<u2").tofile(raw)
r = bpy.ops.import_scene.shrec_scan(
    filepath=str(raw), use_default_isovalue=False, isovalue=float(ct_header["shrec_isovalue"]),
    raw_dims=tuple(reversed(ct.shape)), raw_type="U16", raw_spacing=ct_spacing)
obj = bpy.context.active_object
check(r == {"FINISHED"} and triangles_of(obj) == expected,
      f"raw import: {triangles_of(obj)} triangles, command line {expected}")

# 3. Sharp Remesh of a CAD mesh (fandisk from libcgal-demo), or of TwoCubes.
if cad is not None:
    words = cad.read_text().split()
    nv, nf = int(words[1]), int(words[2])
    v = np.array(words[4:4 + 3 * nv], dtype=np.float32).reshape(nv, 3)
    f = np.array(words[4 + 3 * nv:], dtype=np.int64).reshape(nf, 4)[:, 1:]
    source, cubes, source_file = cad.stem, 100, cad
else:
    from nrrd_min import read_ply  # noqa: E402
    v, f, _ = read_ply(data / "small-cli.ply")
    source, cubes, source_file = "twocubes", 60, data / "small-cli.ply"
me = bpy.data.meshes.new(source)
me.from_pydata(v.tolist(), [], f.tolist())
mesh_object = bpy.data.objects.new(source, me)
bpy.context.collection.objects.link(mesh_object)
bpy.context.view_layer.objects.active = mesh_object
r = bpy.ops.object.shrec_remesh(cubes=cubes)
obj = bpy.context.active_object
expected = cli_triangles("remesh", str(source_file), "--cubes", str(cubes), "-o",
                         str(tmp / "remesh-cli.ply"))
check(r == {"FINISHED"} and triangles_of(obj) == expected,
      f"remesh {source} at {cubes} cubes: {triangles_of(obj)} triangles, command line {expected}")
n_sharp, ends_ok, corners = sharp_edges(obj)
check(n_sharp > 100 and ends_ok, f"remesh: {n_sharp} sharp edges marked, {corners} corners")
check(mesh_object.hide_get(), "the original mesh is hidden, not deleted")

# 4. A bad file is reported, not raised: the operator cancels with the core's message.
bad = tmp / "truncated.nrrd"
bad.write_bytes((data / "flange-ct.nrrd").read_bytes()[:5000])
try:
    r = bpy.ops.import_scene.shrec_scan(filepath=str(bad))
    message = ""
except RuntimeError as e:  # Blender turns an ERROR report into this in background mode
    r, message = {"CANCELLED"}, str(e)
print("bad file:", message)
check(r == {"CANCELLED"} and "SHREC: reading" in message and "truncated.nrrd" in message,
      "a truncated NRRD is reported with the reader's message")
try:
    bpy.ops.import_scene.shrec_scan(filepath=str(raw), raw_dims=(300, 300, 300), raw_type="F64",
                                    raw_spacing=(1, 1, 1))
    message = ""
except RuntimeError as e:
    message = str(e)
check("holds 16000000 bytes after the header" in message and "need 216000000" in message,
      f"a raw file too small for its dimensions: {message!r}")

# 5. The exact messages, as the status bar shows them.
whole = (data / "flange-ct.nrrd").read_bytes()
header_end = whole.index(b"\n\n") + 2
message_of_truncated = (f"SHREC: reading {bad}: NRRD data: expected {len(whole) - header_end} "
                        f"bytes of raw data, found {5000 - header_end}: the data are truncated")
try:
    bpy.ops.import_scene.shrec_scan(filepath=str(bad))
    message = ""
except RuntimeError as e:
    message = str(e)
check(message_of_truncated in message, f"truncated NRRD: {message!r}")
# A mesh with vertices and no faces: nothing to remesh.
me = bpy.data.meshes.new("points")
me.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [])
points = bpy.data.objects.new("points", me)
bpy.context.collection.objects.link(points)
bpy.context.view_layer.objects.active = points
objects_before = len(bpy.data.objects)
try:
    r = bpy.ops.object.shrec_remesh(cubes=20)
    message = ""
except RuntimeError as e:
    r, message = {"CANCELLED"}, str(e)
check("SHREC: the input mesh has no triangles" in message,
      f"a mesh without faces is refused: {message!r}")
check(len(bpy.data.objects) == objects_before and not points.hide_get(),
      "and nothing is added or hidden")
# A NaN isovalue cannot be typed, but an isovalue outside the data is.
try:
    r = bpy.ops.import_scene.shrec_scan(
        filepath=str(data / "flange-ct.nrrd"), use_default_isovalue=False, isovalue=1e9)
    message = ""
except RuntimeError as e:
    message = str(e)
lo, hi = int(ct.min()), int(ct.max())
check(f"SHREC: isovalue 1000000000 is outside the data range [{lo}, {hi}]: the isosurface is empty"
      in message, f"an isovalue outside the data: {message!r}")

print(f"{len(failures)} failures")
if failures:
    sys.exit(1)
