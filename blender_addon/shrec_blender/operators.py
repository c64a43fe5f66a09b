"""The operators. Each prepares its input on Blender's main thread, runs
shrec (on a worker thread with a progress bar and Esc to cancel when
invoked from the UI; directly when run from a script), then builds the
result's mesh object on the main thread."""

import threading
from pathlib import Path

import bpy
import numpy as np
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, IntVectorProperty, StringProperty)
from bpy_extras.io_utils import ImportHelper
from mathutils import Matrix

from . import core, shrec_ffi

METHODS = [
    ("shrec", "SHREC", "Sharp edges and corners kept (the SHREC algorithm)"),
    ("dc", "Dual Contouring", "Plain dual contouring, for comparison"),
    ("mergesharp", "MergeSharp", "MergeSharp, for comparison"),
    ("mc", "Marching Cubes", "Marching Cubes, for comparison (rounds every edge)"),
]
GRADIENTS = [
    ("reliable", "Reliable", "Gradients computed from the scalars, left out near sharp "
     "features where differences are wrong (for scans)"),
    ("central", "Central", "Central differences of the scalars"),
]
INSIDE = [
    ("auto", "Automatic", "The side of the isovalue touching the volume's boundary less"),
    ("below", "Below", "Values below the isovalue are the solid (distance fields, level sets)"),
    ("above", "Above", "Values above the isovalue are the solid (CT: material is bright)"),
]


class _Run:
    """One shrec call, its progress and its cancel flag, shared with the
    worker thread."""

    def __init__(self, call):
        self.call = call
        self.stage = "starting"
        self.fraction = 0.0
        self.cancel = False
        self.result = None
        self.error = None

    def progress(self, stage, fraction):
        self.stage, self.fraction = stage, fraction
        return not self.cancel

    def run(self):
        try:
            self.result = self.call(self.progress)
        except shrec_ffi.ShrecError as e:
            self.error = e
        except Exception as e:  # noqa: BLE001 - shown to the user, never raised into Blender
            self.error = shrec_ffi.ShrecError(shrec_ffi.STATUS_ERROR, f"{type(e).__name__}: {e}")


class _ShrecOperator:
    """Runs `prepare` (main thread, returns a callable taking a progress
    function) and `finish` (main thread, with the shrec_ffi.Mesh)."""

    bl_options = {"REGISTER", "UNDO"}
    _timer = None
    _run = None
    _thread = None

    def prepare(self, context):
        raise NotImplementedError

    def finish(self, context, mesh):
        raise NotImplementedError

    def _prepared(self, context):
        try:
            return self.prepare(context)
        except (core.LibraryError, shrec_ffi.ShrecError, OSError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return None

    def _done(self, context, run):
        if run.error is not None:
            if isinstance(run.error, shrec_ffi.ShrecCancelled):
                self.report({"WARNING"}, "SHREC: cancelled")
            else:
                self.report({"ERROR"}, f"SHREC: {run.error.message}")
            return {"CANCELLED"}
        obj = self.finish(context, run.result)
        for other in context.selected_objects:
            other.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        self.report({"INFO"}, f"SHREC: {len(run.result.triangles)} triangles, "
                              f"{int((run.result.feature_kinds > 0).sum())} feature vertices")
        return {"FINISHED"}

    def execute(self, context):
        call = self._prepared(context)
        if call is None:
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, 1000)
        run = _Run(call)

        def progress(stage, fraction):
            wm.progress_update(int(1000 * fraction))
            return run.progress(stage, fraction)

        run.call = lambda _: call(progress)
        try:
            run.run()
        finally:
            wm.progress_end()
        return self._done(context, run)

    def invoke(self, context, event):
        call = self._prepared(context)
        if call is None:
            return {"CANCELLED"}
        self._run = _Run(call)
        self._thread = threading.Thread(target=self._run.run, daemon=True)
        self._thread.start()
        wm = context.window_manager
        wm.progress_begin(0, 1000)
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        run = self._run
        if event.type == "ESC":
            run.cancel = True
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        wm = context.window_manager
        wm.progress_update(int(1000 * run.fraction))
        context.workspace.status_text_set(
            f"SHREC: {run.stage} {100 * run.fraction:.0f}%   (Esc to cancel)")
        if self._thread.is_alive():
            return {"RUNNING_MODAL"}
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
        return self._done(context, run)


def _common_options(op):
    options = {"method": op.method}
    if op.method != "mc":
        options["neighbourhood"] = int(op.neighbourhood) if op.neighbourhood != "0" else None
    return {k: v for k, v in options.items() if v is not None}


NEIGHBOURHOODS = [
    ("0", "Automatic", "3 for exact gradients, 7 for computed ones"),
    ("3", "3", "3 x 3 x 3"),
    ("5", "5", "5 x 5 x 5"),
    ("7", "7", "7 x 7 x 7"),
    ("9", "9", "9 x 9 x 9"),
]


class SHREC_OT_volume_to_mesh(_ShrecOperator, bpy.types.Operator):
    """Sharp mesh from the selected Volume object's grid (read with pyopenvdb
    from the file it references)"""

    bl_idname = "object.shrec_volume_to_mesh"
    bl_label = "Volume to Sharp Mesh"

    grid: StringProperty(name="Grid", description="The grid to use; empty for the first one",
                         default="")
    use_default_isovalue: BoolProperty(
        name="Default Isovalue", default=True,
        description="0 for a level-set grid, the middle of the value range otherwise")
    isovalue: FloatProperty(name="Isovalue", description="The isovalue when not the default",
                            default=0.0)
    method: EnumProperty(name="Method", items=METHODS, default="shrec")
    gradients: EnumProperty(name="Gradients", items=GRADIENTS, default="reliable")
    neighbourhood: EnumProperty(name="Neighbourhood", items=NEIGHBOURHOODS, default="0",
                                description="The gradient neighbourhood of each cube")
    inside: EnumProperty(name="Inside", items=INSIDE, default="auto")

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "VOLUME"

    def prepare(self, context):
        obj = context.active_object
        values, first, affine, level_set, name = core.vdb_grid(obj, self.grid)
        self._source = obj
        self._name = f"{obj.name} {name} sharp"
        self._affine = affine
        if self.use_default_isovalue:
            iso = 0.0 if level_set else (float(values.min()) + float(values.max())) / 2
        else:
            iso = self.isovalue
        inside = "below" if (level_set and self.inside == "auto") else self.inside
        options = dict(_common_options(self), isovalue=iso, gradients=self.gradients,
                       inside=inside)
        lib = core.library()
        linear = affine[:3, :3]
        scale = linear[0, 0]
        if np.allclose(linear, scale * np.eye(3), rtol=0, atol=1e-12 * abs(scale)) and scale > 0:
            # A uniform voxel size (the usual grid transform): the grid's own
            # spacing and origin, so gradients keep their world units.
            self._affine = None
            spacing = (float(scale),) * 3
            origin = tuple(float(c) for c in affine[:3, :3] @ np.array(first) + affine[:3, 3])
        else:
            spacing, origin = (1.0, 1.0, 1.0), tuple(float(c) for c in first)
        return lambda progress: lib.extract(values, spacing=spacing, origin=origin,
                                            options=options, progress=progress)

    def finish(self, context, mesh):
        flip = False
        a = self._affine
        if a is not None:
            # Index space through a general grid transform.
            positions = mesh.positions.astype(np.float64) @ a[:3, :3].T + a[:3, 3]
            mesh.positions = positions.astype(np.float32)
            flip = np.linalg.det(a[:3, :3]) < 0
        return core.mesh_object(context, self._name, mesh, self._source.matrix_world, flip)


class SHREC_OT_import_scan(_ShrecOperator, bpy.types.Operator, ImportHelper):
    """Import a scan (NRRD, or raw samples) as a sharp mesh"""

    bl_idname = "import_scene.shrec_scan"
    bl_label = "Scan as Sharp Mesh"
    filename_ext = ".nrrd"
    filter_glob: StringProperty(default="*.nrrd;*.nhdr;*.raw;*.bin", options={"HIDDEN"})

    use_default_isovalue: BoolProperty(
        name="Default Isovalue", default=True,
        description="The isovalue the file records (shrec gen writes it), else the middle "
                    "of the value range")
    isovalue: FloatProperty(name="Isovalue", default=0.0)
    method: EnumProperty(name="Method", items=METHODS, default="shrec")
    gradients: EnumProperty(name="Gradients", items=GRADIENTS, default="reliable")
    neighbourhood: EnumProperty(name="Neighbourhood", items=NEIGHBOURHOODS, default="0")
    inside: EnumProperty(name="Inside", items=INSIDE, default="auto")
    scale: FloatProperty(name="Scale", default=0.001, min=1e-9, soft_max=10.0,
                         description="Blender units per unit of the scan (mm to m: 0.001)")
    raw_dims: IntVectorProperty(name="Raw Dimensions", size=3, default=(0, 0, 0), min=0,
                                description="Samples along x, y, z of a raw file (not NRRD)")
    raw_type: EnumProperty(name="Raw Type", default="U16", items=[
        (k, k.lower(), f"{k.lower()} samples") for k in core.RAW_TYPES])
    raw_spacing: FloatVectorProperty(name="Raw Spacing", size=3, default=(1.0, 1.0, 1.0),
                                     min=1e-9)
    raw_big_endian: BoolProperty(name="Big Endian", default=False)
    raw_header_bytes: IntProperty(name="Header Bytes", default=0, min=0)

    def prepare(self, context):
        path = Path(self.filepath)
        self._name = path.stem
        options = dict(_common_options(self), gradients=self.gradients, inside=self.inside)
        if not self.use_default_isovalue:
            options["isovalue"] = self.isovalue
        lib = core.library()
        if path.suffix.lower() in (".nrrd", ".nhdr"):
            return lambda progress: lib.extract_file(path, options=options, progress=progress)
        if 0 in tuple(self.raw_dims):
            raise ValueError(f"{path.name} is not NRRD: give its raw dimensions, type and "
                             "spacing in the import options")
        volume = core.raw_volume(path, tuple(self.raw_dims), self.raw_type,
                                 not self.raw_big_endian, self.raw_header_bytes)
        spacing = tuple(self.raw_spacing)
        return lambda progress: lib.extract(volume, spacing=spacing, options=options,
                                            progress=progress)

    def finish(self, context, mesh):
        return core.mesh_object(context, self._name, mesh, Matrix.Scale(self.scale, 4))


class SHREC_OT_remesh(_ShrecOperator, bpy.types.Operator):
    """Rebuild the selected mesh through its signed distance with sharp edges and
    corners kept: closed and manifold, an alternative to the Remesh modifier"""

    bl_idname = "object.shrec_remesh"
    bl_label = "Sharp Remesh"

    resolution: EnumProperty(name="Resolution", default="CUBES", items=[
        ("CUBES", "Cubes", "Cubes along the longest side of the mesh's bounding box"),
        ("VOXEL", "Voxel Size", "Cube edge length in the mesh's units"),
    ])
    cubes: IntProperty(name="Cubes", default=0, min=0, max=2000,
                       description="Cubes along the longest side; 0 for the preferences' default")
    voxel_size: FloatProperty(name="Voxel Size", default=0.01, min=1e-6, subtype="DISTANCE")
    method: EnumProperty(name="Method", items=METHODS, default="shrec")
    hide_original: BoolProperty(name="Hide Original", default=True)

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def prepare(self, context):
        obj = context.active_object
        positions, triangles = core.mesh_arrays(obj)
        self._source = obj
        if self.resolution == "VOXEL":
            options = {"voxel_size": self.voxel_size}
        else:
            cubes = self.cubes
            if cubes == 0:
                try:
                    cubes = context.preferences.addons[__package__].preferences.default_cubes
                except KeyError:
                    cubes = 200
            options = {"cubes": cubes}
        options["method"] = self.method
        lib = core.library()
        return lambda progress: lib.remesh(positions, triangles, options=options,
                                           progress=progress)

    def finish(self, context, mesh):
        obj = core.mesh_object(context, f"{self._source.name} sharp", mesh,
                               self._source.matrix_world)
        if self.hide_original:
            self._source.hide_set(True)
        return obj


def menu_import(self, context):
    self.layout.operator(SHREC_OT_import_scan.bl_idname, text="Scan as Sharp Mesh (.nrrd, .raw)")


CLASSES = (SHREC_OT_volume_to_mesh, SHREC_OT_import_scan, SHREC_OT_remesh)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
