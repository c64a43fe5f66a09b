"""Sharp meshes from Blender's volume objects, scan files and meshes, with
shrec (the SHREC algorithm): flat faces meet at crisp edges and corners
instead of the rounded or notched ones of Volume to Mesh and Remesh."""

bl_info = {
    "name": "SHREC Sharp Isosurfaces",
    "author": "shrec",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > SHREC; File > Import > Scan as Sharp Mesh",
    "description": "Sharp meshes from volume objects, CT scans (NRRD, raw) and meshes",
    "category": "Import-Export",
}

if "bpy" in locals():
    import importlib

    importlib.reload(core)  # noqa: F821
    importlib.reload(operators)  # noqa: F821
    importlib.reload(panels)  # noqa: F821
else:
    from . import core, operators, panels  # noqa: F401

import bpy


class ShrecPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    library_path: bpy.props.StringProperty(
        name="Library",
        description="The shrec library (libshrec_ffi.so); empty for the one inside the add-on",
        subtype="FILE_PATH",
        default="",
    )
    default_cubes: bpy.props.IntProperty(
        name="Default Remesh Cubes",
        description="Cubes along the longest side for Sharp Remesh when not set on the operator",
        default=200,
        min=8,
        max=2000,
    )

    def draw(self, context):
        self.layout.prop(self, "library_path")
        self.layout.prop(self, "default_cubes")
        try:
            self.layout.label(text=f"shrec {core.library().version} loaded")
        except core.LibraryError as e:
            self.layout.label(text=str(e), icon="ERROR")


def register():
    bpy.utils.register_class(ShrecPreferences)
    operators.register()
    panels.register()


def unregister():
    panels.unregister()
    operators.unregister()
    bpy.utils.unregister_class(ShrecPreferences)
