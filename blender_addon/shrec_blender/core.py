"""What the operators share: the shrec library, volume and mesh data in and
out of Blender's objects, and the sharp edges marked on the result."""

import math
from pathlib import Path

import bpy
import numpy as np

from . import shrec_ffi

HERE = Path(__file__).resolve().parent
LIBRARY_NAME = "libshrec_ffi.so"
_library = None


class LibraryError(Exception):
    pass


def library():
    """The shrec library, loaded once from the preferences' path or from
    inside the add-on."""
    global _library
    if _library is None:
        path = HERE / LIBRARY_NAME
        try:
            prefs = bpy.context.preferences.addons[__package__].preferences
            if prefs.library_path:
                path = Path(bpy.path.abspath(prefs.library_path))
        except (KeyError, AttributeError):
            pass
        if not path.exists():
            raise LibraryError(f"the shrec library is missing: {path}")
        try:
            _library = shrec_ffi.Library(path)
        except (OSError, shrec_ffi.ShrecError) as e:
            raise LibraryError(f"cannot load {path}: {e}") from e
    return _library


# Sharp edges: between two feature vertices (edge or corner) whose faces
# meet at more than this angle. Features of SHREC's output are chains of
# such edges; the angle keeps edges across a narrow flat face unmarked.
SHARP_ANGLE_DEGREES = 30.0


def sharp_edge_flags(positions, triangles, kinds, edges):
    """One flag per edge of `edges` ((e, 2) vertex indices): both ends on a
    feature and the two faces' normals over SHARP_ANGLE_DEGREES apart."""
    n = len(positions)
    p = positions.astype(np.float64)
    t = triangles.astype(np.int64)
    normal = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    length = np.linalg.norm(normal, axis=1)
    normal /= np.where(length > 0, length, 1.0)[:, None]
    a = np.concatenate([t[:, 0], t[:, 1], t[:, 2]])
    b = np.concatenate([t[:, 1], t[:, 2], t[:, 0]])
    face = np.tile(np.arange(len(t)), 3)
    key = np.minimum(a, b) * n + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    key, face = key[order], face[order]
    pair = np.nonzero(key[1:] == key[:-1])[0]
    cosine = np.einsum("ij,ij->i", normal[face[pair]], normal[face[pair + 1]])
    sharp_keys = key[pair][cosine < math.cos(math.radians(SHARP_ANGLE_DEGREES))]
    e = edges.astype(np.int64)
    ekey = np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])
    feature = (kinds[e[:, 0]] > 0) & (kinds[e[:, 1]] > 0)
    return feature & np.isin(ekey, sharp_keys)


def mesh_object(context, name, mesh, matrix=None, flip=False):
    """A new mesh object from a shrec_ffi.Mesh, linked to the active
    collection, with the FeatureKind attribute and sharp edges marked for
    Auto Smooth."""
    positions = np.ascontiguousarray(mesh.positions, dtype=np.float32)
    triangles = np.ascontiguousarray(mesh.triangles, dtype=np.int32)
    if flip:
        triangles = np.ascontiguousarray(triangles[:, [0, 2, 1]])
    nv, nt = len(positions), len(triangles)
    me = bpy.data.meshes.new(name)
    me.vertices.add(nv)
    me.vertices.foreach_set("co", positions.ravel())
    me.loops.add(3 * nt)
    me.loops.foreach_set("vertex_index", triangles.ravel())
    me.polygons.add(nt)
    me.polygons.foreach_set("loop_start", np.arange(0, 3 * nt, 3, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.full(nt, 3, dtype=np.int32))
    me.update(calc_edges=True)
    kinds = np.ascontiguousarray(mesh.feature_kinds, dtype=np.int32)
    attribute = me.attributes.new(name="FeatureKind", type="INT", domain="POINT")
    attribute.data.foreach_set("value", kinds)
    edges = np.empty(2 * len(me.edges), dtype=np.int32)
    me.edges.foreach_get("vertices", edges)
    flags = sharp_edge_flags(positions, triangles, kinds, edges.reshape(-1, 2))
    me.edges.foreach_set("use_edge_sharp", flags)
    me.polygons.foreach_set("use_smooth", np.ones(nt, dtype=bool))
    me.use_auto_smooth = True
    me.auto_smooth_angle = math.pi
    obj = bpy.data.objects.new(name, me)
    if matrix is not None:
        obj.matrix_world = matrix
    context.collection.objects.link(obj)
    return obj


def mesh_arrays(obj):
    """The triangles of a mesh object with its modifiers applied, in the
    object's own coordinates: (positions (n, 3) float32, triangles (m, 3))."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    me = evaluated.to_mesh()
    try:
        me.calc_loop_triangles()
        positions = np.empty(3 * len(me.vertices), dtype=np.float32)
        me.vertices.foreach_get("co", positions)
        triangles = np.empty(3 * len(me.loop_triangles), dtype=np.int32)
        me.loop_triangles.foreach_get("vertices", triangles)
    finally:
        evaluated.to_mesh_clear()
    return positions.reshape(-1, 3), triangles.reshape(-1, 3).astype(np.uint32)


def vdb_grid(volume_object, grid_name=""):
    """The grid `grid_name` (or the first float grid) of the file a Volume
    object references, as (values [z, y, x] float32, first voxel index,
    index-to-grid-world affine (4x4), is a level set, grid name)."""
    try:
        import pyopenvdb as vdb
    except ImportError as e:
        raise LibraryError("pyopenvdb is not available in this Blender "
                           "(Debian: apt-get install python3-openvdb)") from e
    path = bpy.path.abspath(volume_object.data.filepath)
    if not Path(path).is_file():
        raise LibraryError(f"the volume's file does not exist: {path}")
    names = [m["name"] for m in vdb.readAllGridMetadata(path)]
    if not names:
        raise LibraryError(f"{path} holds no grids")
    name = grid_name or names[0]
    if name not in names:
        raise LibraryError(f"{path} has no grid \"{name}\" (it has {', '.join(names)})")
    grid = vdb.read(path, name)
    if grid.valueTypeName not in ("float", "double"):
        raise LibraryError(f"grid \"{name}\" holds {grid.valueTypeName} values; "
                           "a float grid is needed")
    lo, hi = grid.evalActiveVoxelBoundingBox()
    shape = tuple(int(hi[i] - lo[i] + 1) for i in range(3))
    if min(shape) < 2:
        raise LibraryError(f"grid \"{name}\" is {shape} voxels; at least 2 along each axis "
                           "are needed")
    values = np.empty(shape, dtype=np.float32)
    grid.copyToArray(values, ijk=lo)
    t = grid.transform
    o = np.array(t.indexToWorld((0, 0, 0)))
    affine = np.eye(4)
    for axis in range(3):
        unit = [0, 0, 0]
        unit[axis] = 1
        affine[:3, axis] = np.array(t.indexToWorld(tuple(unit))) - o
    affine[:3, 3] = o
    level_set = grid.gridClass == vdb.GridClass.LEVEL_SET
    return np.ascontiguousarray(values.transpose(2, 1, 0)), tuple(lo), affine, level_set, name


RAW_TYPES = {
    "U8": np.uint8,
    "I16": np.int16,
    "U16": np.uint16,
    "I32": np.int32,
    "F32": np.float32,
    "F64": np.float64,
}


def raw_volume(path, dims, scalar_type, little_endian=True, header_bytes=0):
    """A raw volume file: dims x, y, z samples of `scalar_type`, x fastest."""
    dtype = np.dtype(RAW_TYPES[scalar_type]).newbyteorder("<" if little_endian else ">")
    count = int(dims[0]) * int(dims[1]) * int(dims[2])
    size = Path(path).stat().st_size - header_bytes
    if size < count * dtype.itemsize:
        raise LibraryError(f"{path} holds {size} bytes after the header; {dims[0]} x {dims[1]} "
                           f"x {dims[2]} samples of {scalar_type.lower()} need "
                           f"{count * dtype.itemsize}")
    data = np.fromfile(path, dtype=dtype, count=count, offset=header_bytes)
    return np.ascontiguousarray(data.astype(dtype.newbyteorder("="))).reshape(
        int(dims[2]), int(dims[1]), int(dims[0]))
