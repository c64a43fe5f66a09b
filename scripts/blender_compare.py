"""Our add-on against Blender's own tools on the same inputs, headless:
writes triangle PLYs for `shrec eval` and, under xvfb-run, a side-by-side
render. Run through scripts/blender-compare.sh, which evaluates the PLYs.

    blender -b --factory-startup --python scripts/blender_compare.py -- ZIP OUTDIR [fandisk.off]

For each input (a rotated box built here, and a CAD mesh): the mesh's level
set written by pyopenvdb (voxel size L/200, half width 6 voxels) and read
back as a Volume object; then
  - shrec-volume: the add-on's Volume to Sharp Mesh on that Volume object,
  - volume-to-mesh: Blender's Volume to Mesh modifier on the same object,
  - shrec-remesh: the add-on's Sharp Remesh of the mesh (200 cubes),
  - remesh-sharp: Blender's Remesh modifier, SHARP, octree depth 8.
"""
import json
import math
import sys
import time
from pathlib import Path

import addon_utils
import bmesh
import bpy
import numpy as np
import pyopenvdb as vdb

args = sys.argv[sys.argv.index("--") + 1:]
zip_path, out = Path(args[0]), Path(args[1])
rest = [a for a in args[2:] if not a.startswith("--")]
cad = Path(rest[0]) if rest else None
out.mkdir(parents=True, exist_ok=True)
for o in list(bpy.data.objects):  # the start-up scene's cube, camera and light
    bpy.data.objects.remove(o)
bpy.ops.preferences.addon_install(filepath=str(zip_path), overwrite=True)
addon_utils.enable("shrec_blender", default_set=True)
CUBES = 200
HALF_WIDTH = 6.0


def write_ply(path, positions, triangles):
    with open(path, "wb") as f:
        f.write((f"ply\nformat binary_little_endian 1.0\nelement vertex {len(positions)}\n"
                 "property float x\nproperty float y\nproperty float z\n"
                 f"element face {len(triangles)}\nproperty list uchar int vertex_indices\n"
                 "end_header\n").encode())
        f.write(np.asarray(positions, "<f4").tobytes())
        faces = np.empty(len(triangles), dtype=[("n", "u1"), ("i", "<i4", 3)])
        faces["n"], faces["i"] = 3, triangles
        f.write(faces.tobytes())


def evaluated_triangles(obj):
    """World-space triangles of an object with its modifiers applied."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    ev = obj.evaluated_get(depsgraph)
    me = ev.to_mesh()
    bm = bmesh.new()
    bm.from_mesh(me)
    bmesh.ops.triangulate(bm, faces=bm.faces[:])
    bm.transform(obj.matrix_world)
    positions = np.array([v.co[:] for v in bm.verts], dtype=np.float32)
    bm.verts.index_update()
    triangles = np.array([[v.index for v in f.verts] for f in bm.faces], dtype=np.int32)
    bm.free()
    ev.to_mesh_clear()
    return positions, triangles


def mesh_from(name, v, f):
    me = bpy.data.meshes.new(name)
    me.from_pydata(np.asarray(v).tolist(), [], np.asarray(f).tolist())
    obj = bpy.data.objects.new(name, me)
    bpy.context.collection.objects.link(obj)
    return obj


def activate(obj):
    for o in bpy.context.selected_objects:
        o.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def level_set_volume(name, v, f, voxel):
    grid = vdb.FloatGrid.createLevelSetFromPolygons(
        np.asarray(v, np.float64), triangles=np.asarray(f, np.int32),
        transform=vdb.createLinearTransform(voxelSize=voxel), halfWidth=HALF_WIDTH)
    grid.name = "surface"
    path = out / f"{name}.vdb"
    vdb.write(str(path), grids=[grid])
    bpy.ops.object.volume_import(filepath=str(path))
    return bpy.context.active_object


records = []
objects = {}


def timed(label, name, fn):
    # The modifiers run when the evaluated mesh is asked for: both count.
    t = time.perf_counter()
    obj = fn()
    p, tri = evaluated_triangles(obj)
    seconds = time.perf_counter() - t
    ply = out / f"{name}-{label}.ply"
    write_ply(ply, p, tri)
    records.append({"input": name, "method": label, "ply": str(ply), "triangles": len(tri),
                    "seconds": seconds})
    obj.hide_set(True)
    obj.hide_render = True
    objects[(name, label)] = obj
    return obj


def compare(name, v, f):
    v = np.asarray(v, np.float64)
    write_ply(out / f"{name}-ideal.ply", v, f)
    longest = float((v.max(0) - v.min(0)).max())
    voxel = longest / CUBES
    source = mesh_from(name, v, f)
    volume = level_set_volume(name, v, f, voxel)

    def ours_volume():
        activate(volume)
        assert bpy.ops.object.shrec_volume_to_mesh() == {"FINISHED"}
        return bpy.context.active_object

    def volume_to_mesh():
        holder = mesh_from(f"{name}-v2m", [], [])
        m = holder.modifiers.new("v2m", "VOLUME_TO_MESH")
        m.object = volume
        m.grid_name = "surface"
        m.threshold = 0.0
        m.adaptivity = 0.0
        return holder

    def ours_remesh():
        activate(source)
        assert bpy.ops.object.shrec_remesh(cubes=CUBES, hide_original=False) == {"FINISHED"}
        return bpy.context.active_object

    def remesh_sharp():
        copy = mesh_from(f"{name}-sharp", v, f)
        m = copy.modifiers.new("remesh", "REMESH")
        m.mode = "SHARP"
        m.octree_depth = 8
        m.use_remove_disconnected = False
        return copy

    timed("shrec-volume", name, ours_volume)
    timed("volume-to-mesh", name, volume_to_mesh)
    timed("shrec-remesh", name, ours_remesh)
    timed("remesh-sharp", name, remesh_sharp)
    source.hide_set(True)
    source.hide_render = True
    volume.hide_set(True)
    volume.hide_render = True


# A box of 1 x 0.8 x 0.6 turned about three axes: no face on a grid plane.
corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.4, 0.4) for z in (-0.3, 0.3)])
a, b, c = 0.31, 0.52, 0.73
rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
box = corners @ (rz @ ry @ rx).T
quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
box_tris = [t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]
compare("box", box, box_tris)
if cad is not None:
    words = cad.read_text().split()
    nv, nf = int(words[1]), int(words[2])
    v = np.array(words[4:4 + 3 * nv], dtype=np.float64).reshape(nv, 3)
    f = np.array(words[4 + 3 * nv:], dtype=np.int64).reshape(nf, 4)[:, 1:]
    compare(cad.stem, v, f)
(out / "records.json").write_text(json.dumps(records, indent=1))


def render_each(name, labels):
    """Each result alone, from the same camera, rendered with Workbench to
    OUTDIR/NAME-LABEL.png (needs a display: run under xvfb-run);
    scripts/blender-compare.sh puts them side by side."""
    from mathutils import Vector

    scene = bpy.context.scene
    depsgraph = bpy.context.evaluated_depsgraph_get()
    first = objects[(name, labels[0])].evaluated_get(depsgraph)
    corners = np.array([(first.matrix_world @ Vector(c))[:] for c in first.bound_box])
    lo, hi = corners.min(0), corners.max(0)
    centre, extent = (lo + hi) / 2, float((hi - lo).max())
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = 1.15 * extent
    view = np.array([0.45, -1.0, 0.6])
    view /= np.linalg.norm(view)
    cam.location = tuple(centre + 4 * extent * view)
    cam.data.clip_end = 20 * extent
    cam.rotation_euler = Vector(tuple(-view)).to_track_quat("-Z", "Y").to_euler()
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = "SINGLE"
    scene.render.resolution_x = scene.render.resolution_y = 700
    for label in labels:
        for (n, lab), o in objects.items():
            o.hide_render = not (n == name and lab == label)
        scene.render.filepath = str(out / f"{name}-{label}.png")
        bpy.ops.render.render(write_still=True)


if "--render" in sys.argv:
    target = cad.stem if cad is not None else "box"
    render_each(target, ["shrec-remesh", "remesh-sharp", "volume-to-mesh"])
print("COMPARE_JSON", json.dumps(records))
