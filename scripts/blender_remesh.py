"""Remeshes a mesh with Blender's Remesh modifier, headless, and writes a triangle PLY.

    blender -b --factory-startup --python scripts/blender_remesh.py -- \
        IN.{off,ply,obj} OUT.ply --mode SHARP --octree-depth 8 [--scale 0.9] [--sharpness 1.0]
    blender -b --factory-startup --python scripts/blender_remesh.py -- \
        IN.{off,ply,obj} OUT.ply --mode VOXEL --voxel-size S [--adaptivity 0]

Written for Blender 3.4 (Debian's /usr/bin/blender). Set BLENDER_USER_CONFIG
and BLENDER_USER_SCRIPTS to empty temporary folders so no user configuration
or add-on changes the result; scripts/remesh_peers.py does.

Modes BLOCKS, SMOOTH and SHARP are the octree remesher (dualcon), VOXEL the
OpenVDB one. Both make quads: the result is triangulated before it is
written, so OUT.ply holds positions and triangles only.

Prints one line to stdout, `REMESH_JSON {...}`, with the mode, its main
parameter (octree depth or voxel size), all modifier settings, the seconds
the modifier evaluation took (not import, triangulation or export) and the
vertex and triangle counts of the result. On any error prints a message
starting with `blender_remesh: error:` and exits with status 1.
"""

import argparse
import itertools
import json
import os
import sys
import time
import traceback

import bmesh
import bpy

OCTREE_MODES = ("BLOCKS", "SMOOTH", "SHARP")
MODES = OCTREE_MODES + ("VOXEL",)
# The modifier's voxel_size has this hard minimum: Blender would silently
# clamp a smaller value, so the script refuses it instead.
MIN_VOXEL_SIZE = 1e-4


class Failure(Exception):
    """An error with a message meant for the user, printed without a traceback."""


class ArgumentParser(argparse.ArgumentParser):
    # argparse exits with status 2 on a usage error; every error of this
    # script exits with status 1 so callers test a single code.
    def error(self, message):
        self.print_usage(sys.stderr)
        raise Failure(message)


def parse_args(argv):
    p = ArgumentParser(prog="blender_remesh.py",
                       description=__doc__.splitlines()[0])
    p.add_argument("input", help="mesh to remesh: .off, .ply or .obj")
    p.add_argument("output", help="triangle PLY to write")
    p.add_argument("--mode", required=True, choices=MODES)
    p.add_argument("--octree-depth", type=int,
                   help="octree modes: 2^depth cells along the longest side over --scale")
    p.add_argument("--scale", type=float, default=0.9,
                   help="octree modes: mesh size over grid size, in (0, 0.99]")
    p.add_argument("--sharpness", type=float, default=1.0,
                   help="SHARP mode: how sharp corners and edges are kept")
    p.add_argument("--voxel-size", type=float, help="VOXEL mode: voxel edge length")
    p.add_argument("--adaptivity", type=float, default=0.0,
                   help="VOXEL mode: 0 keeps the uniform grid; more merges faces in flat areas")
    p.add_argument("--ascii", action="store_true", help="write ASCII instead of binary PLY")
    a = p.parse_args(argv)
    if a.mode in OCTREE_MODES:
        if a.octree_depth is None:
            p.error(f"--mode {a.mode} needs --octree-depth")
        if not 1 <= a.octree_depth <= 24:
            p.error("--octree-depth must be in 1..24 (the modifier's range)")
        if not 0.0 < a.scale <= 0.99:
            p.error("--scale must be in (0, 0.99] (the modifier's range)")
    else:
        if a.voxel_size is None:
            p.error("--mode VOXEL needs --voxel-size")
        if a.voxel_size < MIN_VOXEL_SIZE:
            p.error(f"--voxel-size {a.voxel_size} is below Blender's minimum {MIN_VOXEL_SIZE}; "
                    "scale the mesh up instead")
    return a


def script_args():
    # Blender keeps its own arguments in sys.argv; the script's follow "--".
    argv = sys.argv
    return argv[argv.index("--") + 1:] if "--" in argv else []


def read_off(path):
    """Returns (flat xyz list, face sizes, flat vertex indices) of an ASCII OFF file.

    Accepts comments ('#' to the end of a line), the counts on the header
    line or the next, the COFF/NOFF/STOFF variants (extra values after the
    coordinates are ignored) and colours after the indices of a face.
    """
    with open(path, encoding="utf-8", errors="replace") as f:
        lines = (line.split("#", 1)[0].split() for line in f)
        lines = [t for t in lines if t]
    if not lines:
        raise Failure(f"{path}: empty file")
    header = lines[0]
    keyword = header[0]
    if not keyword.endswith("OFF") or keyword.startswith(("4", "n")):
        raise Failure(f"{path}: expected an OFF header, got {keyword!r} "
                      "(4D and nD OFF are not supported)")
    if "BINARY" in header[1:]:
        raise Failure(f"{path}: binary OFF is not supported")
    rest = lines[1:]
    counts = header[1:]
    if not counts and rest:
        counts, rest = rest[0], rest[1:]
    try:
        nv, nf = int(counts[0]), int(counts[1])
    except (IndexError, ValueError):
        raise Failure(f"{path}: bad counts line {' '.join(counts)!r}") from None
    if len(rest) < nv + nf:
        raise Failure(f"{path}: {nv} vertices and {nf} faces announced, "
                      f"only {len(rest)} lines follow")
    coords = []
    sizes = []
    indices = []
    try:
        for t in rest[:nv]:
            coords.extend(float(x) for x in t[:3])
            if len(t) < 3:
                raise ValueError(f"vertex line {' '.join(t)!r}")
        for t in rest[nv:nv + nf]:
            n = int(t[0])
            face = [int(x) for x in t[1:1 + n]]
            if n < 3 or len(face) < n:
                raise ValueError(f"face line {' '.join(t)!r}")
            if min(face) < 0 or max(face) >= nv:
                raise ValueError(f"face line {' '.join(t)!r} indexes outside 0..{nv - 1}")
            sizes.append(n)
            indices.extend(face)
    except ValueError as e:
        raise Failure(f"{path}: {e}") from None
    return coords, sizes, indices


def mesh_object_from_off(path):
    coords, sizes, indices = read_off(path)
    name = os.path.splitext(os.path.basename(path))[0]
    mesh = bpy.data.meshes.new(name)
    # Filling the arrays with foreach_set is far faster than from_pydata.
    mesh.vertices.add(len(coords) // 3)
    mesh.vertices.foreach_set("co", coords)
    mesh.loops.add(len(indices))
    mesh.loops.foreach_set("vertex_index", indices)
    mesh.polygons.add(len(sizes))
    mesh.polygons.foreach_set("loop_start", [0, *itertools.accumulate(sizes)][:-1])
    mesh.polygons.foreach_set("loop_total", sizes)
    mesh.update(calc_edges=True)
    # validate() deletes what Blender cannot hold (repeated indices in a
    # face, duplicate faces); that changes the input, so say so.
    if mesh.validate(verbose=False):
        print(f"blender_remesh: warning: Blender repaired {path} "
              f"({len(sizes)} faces read, {len(mesh.polygons)} kept)", file=sys.stderr)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def import_with_operator(path, ext):
    before = set(bpy.data.objects)
    if ext == ".ply":
        result = bpy.ops.import_mesh.ply(filepath=path)
    else:
        # The OBJ importer turns Y-up files into Blender's Z-up by default;
        # forward Y, up Z keeps the file's coordinates, which the evaluation
        # against the input needs.
        result = bpy.ops.wm.obj_import(filepath=path, forward_axis="Y", up_axis="Z")
    if "FINISHED" not in result:
        raise Failure(f"{path}: Blender's importer failed ({result})")
    new = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    if not new:
        raise Failure(f"{path}: the importer created no mesh")
    # An OBJ with several objects imports as several: one mesh is remeshed.
    # The vertices on their seams stay doubled, which the remeshers, working
    # on a volume, do not mind.
    bpy.ops.object.select_all(action="DESELECT")
    for o in new:
        o.select_set(True)
    bpy.context.view_layer.objects.active = new[0]
    if len(new) > 1:
        bpy.ops.object.join()
    obj = bpy.context.view_layer.objects.active
    # The modifier works in object space and the exporter writes world
    # space: baking the transform keeps both in the file's frame.
    obj.data.transform(obj.matrix_world)
    obj.matrix_world.identity()
    return obj


def load_mesh(path):
    if not os.path.isfile(path):
        raise Failure(f"{path}: no such file")
    ext = os.path.splitext(path)[1].lower()
    if ext == ".off":
        obj = mesh_object_from_off(path)
    elif ext in (".ply", ".obj"):
        obj = import_with_operator(path, ext)
    else:
        raise Failure(f"{path}: expected a .off, .ply or .obj file")
    if len(obj.data.polygons) == 0:
        raise Failure(f"{path}: no faces")
    return obj


def clear_scene():
    # Factory startup has a cube, a camera and a light; the PLY exporter
    # writes every mesh of the scene, so only the remeshed one may remain.
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for mesh in list(bpy.data.meshes):
        bpy.data.meshes.remove(mesh)


def modifier_settings(a):
    if a.mode in OCTREE_MODES:
        s = {"octree_depth": a.octree_depth, "scale": a.scale,
             # Removing disconnected pieces would silently drop small
             # components (holes' walls, thin parts) of CAD meshes.
             "use_remove_disconnected": False}
        if a.mode == "SHARP":
            s["sharpness"] = a.sharpness
        return s
    return {"voxel_size": a.voxel_size, "adaptivity": a.adaptivity}


def remesh(obj, mode, settings):
    """Returns the remeshed mesh (a new datablock) and the evaluation seconds."""
    # Evaluate the scene first so the timed evaluation below is the
    # modifier's alone, not the first evaluation of the imported mesh.
    bpy.context.evaluated_depsgraph_get()
    mod = obj.modifiers.new("Remesh", "REMESH")
    mod.mode = mode
    mod.use_smooth_shade = False
    for key, value in settings.items():
        setattr(mod, key, value)
    start = time.perf_counter()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    seconds = time.perf_counter() - start
    mesh = bpy.data.meshes.new_from_object(evaluated)
    obj.modifiers.remove(mod)
    return mesh, seconds


def triangulate(mesh):
    bm = bmesh.new()
    bm.from_mesh(mesh)
    # BEAUTY picks, per quad, the diagonal that gives the better-shaped pair.
    bmesh.ops.triangulate(bm, faces=bm.faces[:], quad_method="BEAUTY", ngon_method="BEAUTY")
    bm.to_mesh(mesh)
    bm.free()


def export_ply(path, ascii_format):
    # The exporter writes every object of the scene; clear_scene() left one.
    # Normals, UVs and colours are off so the file holds positions and faces.
    result = bpy.ops.export_mesh.ply(
        filepath=path, check_existing=False, use_ascii=ascii_format,
        use_selection=False, use_mesh_modifiers=True,
        use_normals=False, use_uv_coords=False, use_colors=False,
        global_scale=1.0, axis_forward="Y", axis_up="Z")
    if "FINISHED" not in result:
        raise Failure(f"{path}: Blender's PLY exporter failed ({result})")


def main():
    a = parse_args(script_args())
    output = os.path.abspath(a.output)
    if not os.path.isdir(os.path.dirname(output)):
        raise Failure(f"{a.output}: its folder does not exist")
    clear_scene()
    obj = load_mesh(os.path.abspath(a.input))
    input_vertices, input_faces = len(obj.data.vertices), len(obj.data.polygons)
    settings = modifier_settings(a)
    mesh, seconds = remesh(obj, a.mode, settings)
    if len(mesh.polygons) == 0:
        raise Failure(f"the {a.mode} remesher produced no faces from {a.input}")
    triangulate(mesh)
    # Swapping the result into the object (rather than applying the
    # modifier) leaves one modifier-free mesh for the exporter.
    old = obj.data
    obj.data = mesh
    bpy.data.meshes.remove(old)
    export_ply(output, a.ascii)
    report = {
        "mode": a.mode,
        "parameter": a.octree_depth if a.mode in OCTREE_MODES else a.voxel_size,
        "settings": settings,
        "seconds": seconds,
        "vertices": len(mesh.vertices),
        "triangles": len(mesh.polygons),
        "input_vertices": input_vertices,
        "input_faces": input_faces,
        "blender": bpy.app.version_string,
    }
    print("REMESH_JSON " + json.dumps(report), flush=True)


if __name__ == "__main__":
    # Blender reports an exception in a --python script and still exits
    # with status 0, so every failure is turned into status 1 here.
    try:
        main()
    except Failure as e:
        print(f"blender_remesh: error: {e}", file=sys.stderr, flush=True)
        sys.exit(1)
    except Exception:
        traceback.print_exc()
        print("blender_remesh: error: unexpected failure (traceback above)",
              file=sys.stderr, flush=True)
        sys.exit(1)
