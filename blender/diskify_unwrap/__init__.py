"""Diskify Unwrap: UV > Diskify Unwrap in Edit Mode. Seams from a disk segmentation (every chart a
topological disk) or a cut of every component into one disk, unwrapped and packed by Diskify.

The Python module `diskify` is loaded from this add-on's folder (the zip that
`cmake --build build --target blender-addon` makes bundles it) or from the system's
site-packages (Debian's Blender runs the system's Python 3.11).
"""

bl_info = {
    "name": "Diskify Unwrap",
    "author": "Diskify",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport / UV Editor > Edit Mode > UV > Diskify Unwrap",
    "description": "UV unwrap with disk charts: seams from a disk segmentation (Diskify)",
    "category": "UV",
}

import time

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty


def load_diskify():
    """The module `diskify`: the add-on's own copy, else the system's."""
    try:
        from . import diskify as module
        return module
    except ImportError as bundled:
        try:
            import diskify as module
            return module
        except ImportError:
            raise ImportError(f"Diskify's Python module is not installed ({bundled})") from None


def _option(tool, name):
    try:
        for o in load_diskify().options(tool):
            if o["name"] == name:
                return o
    except ImportError:
        pass
    return None


def _choices(name, fallback):
    o = _option("segment", name)
    values = o["choices"] if o and o["choices"] else fallback
    return [(v, v, "") for v in values]


def _default(name, fallback, kind=float):
    o = _option("segment", name)
    try:
        return kind(o["default"]) if o and o["default"] else fallback
    except ValueError:
        return fallback


def mesh_arrays(mesh):
    """V (n, 3), F (triangles as an (m, 3) array, else a list of polygons), loop_start and
    loop_total of a Blender mesh, read without Python loops over the vertices."""
    n, m, n_loops = len(mesh.vertices), len(mesh.polygons), len(mesh.loops)
    V = np.empty(n * 3)
    mesh.vertices.foreach_get("co", V)
    loop_vertex = np.empty(n_loops, dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loop_vertex)
    start = np.empty(m, dtype=np.int32)
    total = np.empty(m, dtype=np.int32)
    mesh.polygons.foreach_get("loop_start", start)
    mesh.polygons.foreach_get("loop_total", total)
    if m and np.all(total == 3) and np.array_equal(start, np.arange(m) * 3):
        F = loop_vertex.reshape(m, 3)
    else:
        F = [loop_vertex[s:s + t] for s, t in zip(start.tolist(), total.tolist())]
    return V.reshape(n, 3), F, start, total


def loop_uvs(result, start, total):
    """Per Blender loop (corner of a polygon), its UV by the fan rule: polygon p's triangles are
    (v0, vk, vk+1), so v0 and v1 take corners 0 and 1 of its first triangle and vk (k >= 2)
    corner 2 of triangle k - 2. Also the number of polygons a seam crosses (a corner with two
    UVs among its fan triangles: Blender keeps one UV per corner)."""
    first = np.concatenate([[0], np.cumsum(total - 2)[:-1]]).astype(np.int64)
    k = np.arange(int(total.sum())) - np.repeat(start, total)
    triangle = np.repeat(first, total) + np.maximum(k - 2, 0)
    corner = np.minimum(k, 2)
    uv = result.uv[triangle, corner]
    # Within a polygon, triangle t shares v0 with t - 1 and its corner 1 is t - 1's corner 2.
    later = np.ones(len(result.triangles), dtype=bool)
    later[first] = False
    ui = result.uv_index
    bad = later & ((ui[:, 0] != np.roll(ui[:, 0], 1)) | (ui[:, 1] != np.roll(ui[:, 2], 1)))
    crossed = len(np.unique(result.face[bad]))
    return uv, crossed


def seam_mask(mesh, seams):
    """Per Blender edge: is it one of Diskify's seams (vertex pairs)?"""
    edges = np.empty(len(mesh.edges) * 2, dtype=np.int64)
    mesh.edges.foreach_get("vertices", edges)
    edges = np.sort(edges.reshape(-1, 2), axis=1)
    n = max(len(mesh.vertices), 1)
    keys = edges[:, 0] * n + edges[:, 1]
    wanted = seams[:, 0].astype(np.int64) * n + seams[:, 1] if len(seams) else np.empty(0)
    return np.isin(keys, wanted)


class UV_OT_diskify_unwrap(bpy.types.Operator):
    """Unwrap with Diskify: every chart a topological disk (segment), or one disk per connected
    piece (cut); marks the seams and packs the charts"""

    bl_idname = "uv.diskify_unwrap"
    bl_label = "Diskify Unwrap"
    bl_options = {"REGISTER", "UNDO"}

    pipeline: EnumProperty(
        name="Charts",
        items=[("segment", "Disk charts", "Segment into topological disks (diskify-segment)"),
               ("cut", "One disk per piece", "Cut every connected piece open into one disk "
                "(diskify-cut)")],
        default="segment")
    method: EnumProperty(name="Method", description="Unwrapping of each disk",
                         items=_choices("param", ["slim", "tutte", "mvc", "harmonic", "lscm", "arap"]),
                         default=_default("param", "slim", str))  # the tools' default
    padding: FloatProperty(name="Padding", description="Gap between charts, in pixels at the "
                           "resolution", default=_default("padding", 4.0), min=0.0, max=1024.0)
    resolution: IntProperty(name="Resolution", description="Texture side in pixels the padding "
                            "refers to", default=_default("resolution", 1024, int), min=1,
                            max=32768)
    seed: IntProperty(name="Seed", description="Random seed (the same seed, the same UVs)",
                      default=0, min=0)
    uv_map: EnumProperty(name="UV Map",
                         items=[("NEW", "New", "Write into a new UV map"),
                                ("ACTIVE", "Active", "Write into the active UV map")],
                         default="NEW")
    uv_name: StringProperty(name="Name", description="Name of the new UV map",
                            default="Diskify")
    mark_seams: BoolProperty(name="Mark Seams", description="Replace the mesh's seams with "
                             "Diskify's", default=True)
    pack: EnumProperty(
        name="Pack",
        items=[("DISKIFY", "Diskify", "Each mesh's charts fill the UV square (Diskify's packer)"),
               ("BLENDER", "Into shared UV space", "Blender's Pack Islands over every selected "
                "mesh together, into the one UV square")],
        default="DISKIFY")

    @classmethod
    def poll(cls, context):
        return context.mode == "EDIT_MESH"

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self)

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "pipeline")
        layout.prop(self, "method")
        if hasattr(self, "max_distortion"):
            layout.prop(self, "max_distortion")
            if self.max_distortion == "VALUE":
                layout.prop(self, "max_distortion_value")
        layout.prop(self, "padding")
        layout.prop(self, "resolution")
        layout.prop(self, "seed")
        row = layout.row()
        row.prop(self, "uv_map", expand=True)
        if self.uv_map == "NEW":
            layout.prop(self, "uv_name")
        layout.prop(self, "mark_seams")
        layout.prop(self, "pack")

    def diskify_options(self):
        options = dict(quiet=True, param=self.method, padding=self.padding,
                       resolution=self.resolution, seed=self.seed)
        if hasattr(self, "max_distortion"):  # the tools' words: auto, none or a number
            options["max_distortion"] = (repr(self.max_distortion_value)
                                         if self.max_distortion == "VALUE"
                                         else self.max_distortion.lower())
        return options

    def execute(self, context):
        try:
            diskify = load_diskify()
        except ImportError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        objects = [o for o in context.objects_in_mode_unique_data if o.type == "MESH"]
        if not objects:
            self.report({"ERROR"}, "Diskify: no mesh in Edit Mode")
            return {"CANCELLED"}
        begin = time.perf_counter()
        bpy.ops.object.mode_set(mode="OBJECT")
        charts = seams = crossed = 0
        try:
            for obj in objects:
                mesh = obj.data
                if not mesh.polygons:
                    continue
                V, F, start, total = mesh_arrays(mesh)
                run = diskify.cut if self.pipeline == "cut" else diskify.segment
                result = run(V, F, **self.diskify_options())
                uv, n_crossed = loop_uvs(result, start, total)
                if self.uv_map == "NEW" or not mesh.uv_layers.active:
                    layer = mesh.uv_layers.new(name=self.uv_name or "Diskify")
                    if layer is None:
                        raise RuntimeError(f"{obj.name}: no room for another UV map")
                    mesh.uv_layers.active = layer
                else:
                    layer = mesh.uv_layers.active
                layer.data.foreach_set("uv", uv.ravel())
                if self.mark_seams:
                    mask = seam_mask(mesh, result.seams)
                    mesh.edges.foreach_set("use_seam", mask)
                    seams += int(mask.sum())
                mesh.update()
                charts += result.charts
                crossed += n_crossed
        except Exception as e:  # diskify.Error and anything else: the status bar, no traceback
            bpy.ops.object.mode_set(mode="EDIT")
            self.report({"ERROR"}, f"Diskify: {e}")
            return {"CANCELLED"}
        finally:
            if context.mode != "EDIT_MESH":
                bpy.ops.object.mode_set(mode="EDIT")
        if self.pack == "BLENDER":
            bpy.ops.mesh.select_all(action="SELECT")
            bpy.ops.uv.select_all(action="SELECT")
            bpy.ops.uv.pack_islands(rotate=False, margin=self.padding / self.resolution)
        message = (f"Diskify: {len(objects)} mesh{'es' if len(objects) > 1 else ''}, "
                   f"{charts} charts, {seams} seam edges, {time.perf_counter() - begin:.2f} s")
        if crossed:
            self.report({"WARNING"}, message + f"; {crossed} n-gons are crossed by a seam "
                        "(Blender keeps one UV per corner: they follow their fan triangles)")
        else:
            self.report({"INFO"}, message)
        return {"FINISHED"}


# Max distortion, when the tools have that option (the add-on follows the module's options): the
# tools take "auto" (their default: a bound chosen per method), "none" or a number, so the panel
# offers the three, with the number in a field of its own.
_max_distortion = _option("segment", "max_distortion")
if _max_distortion is not None:
    _word = str(_max_distortion["default"] or "auto").lower()
    UV_OT_diskify_unwrap.__annotations__["max_distortion"] = EnumProperty(
        name="Max Distortion", description=_max_distortion["help"],
        items=[("AUTO", "Auto", "The tools' default bound for the method"),
               ("NONE", "None", "No bound: charts are split only where they overlap"),
               ("VALUE", "Value", "Split every chart whose distortion exceeds the value")],
        default=_word.upper() if _word in ("auto", "none") else "VALUE")
    try:
        _value = float(_word)
    except ValueError:
        _value = 1.0
    UV_OT_diskify_unwrap.__annotations__["max_distortion_value"] = FloatProperty(
        name="Bound", description="Largest distortion a chart may keep", default=_value,
        min=0.0)


def menu_func(self, context):
    self.layout.separator()
    self.layout.operator_context = "INVOKE_DEFAULT"
    self.layout.operator(UV_OT_diskify_unwrap.bl_idname)


def register():
    bpy.utils.register_class(UV_OT_diskify_unwrap)
    bpy.types.VIEW3D_MT_uv_map.append(menu_func)  # 3D Viewport, Edit Mode: UV
    bpy.types.IMAGE_MT_uvs.append(menu_func)  # UV Editor: UV


def unregister():
    bpy.types.IMAGE_MT_uvs.remove(menu_func)
    bpy.types.VIEW3D_MT_uv_map.remove(menu_func)
    bpy.utils.unregister_class(UV_OT_diskify_unwrap)
