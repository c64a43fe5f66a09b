"""The sidebar panel (View3D > Sidebar > SHREC)."""

import bpy


class SHREC_PT_sidebar(bpy.types.Panel):
    bl_label = "SHREC Sharp Meshes"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "SHREC"

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        col = layout.column(align=True)
        col.operator("object.shrec_volume_to_mesh", icon="VOLUME_DATA")
        col.operator("object.shrec_remesh", icon="MOD_REMESH")
        col.operator("import_scene.shrec_scan", icon="IMPORT")
        if obj is not None and obj.type == "MESH" and "FeatureKind" in obj.data.attributes:
            me = obj.data
            sharp = sum(1 for e in me.edges if e.use_edge_sharp)
            layout.label(text=f"{len(me.polygons)} triangles, {sharp} sharp edges")
        layout.label(text="Esc cancels a running extraction")


def register():
    bpy.utils.register_class(SHREC_PT_sidebar)


def unregister():
    bpy.utils.unregister_class(SHREC_PT_sidebar)
