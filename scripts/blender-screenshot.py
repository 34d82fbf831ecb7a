"""The README's picture of the add-on, rendered headless in Blender:

    blender -b --factory-startup -P scripts/blender-screenshot.py -- MESH OUT.png

Installs build/blender/diskify_unwrap.zip (DISKIFY_ADDON_ZIP), runs UV > Diskify Unwrap on
MESH, and writes OUT.png: left, a Workbench render of the mesh textured with Blender's color
grid through the new UV map; right, the UV layout Blender exports for that map.
"""

import os
import pathlib
import sys
import tempfile

import bpy
import numpy as np

mesh_path, out_path = sys.argv[sys.argv.index("--") + 1:][:2]
source = pathlib.Path(__file__).resolve().parents[1]
zip_path = os.environ.get("DISKIFY_ADDON_ZIP", str(source / "build/blender/diskify_unwrap.zip"))
work = pathlib.Path(tempfile.mkdtemp(prefix="diskify-shot-"))
os.environ["BLENDER_USER_SCRIPTS"] = str(work / "scripts")
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="diskify_unwrap")

for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
bpy.ops.wm.obj_import(filepath=mesh_path)
obj = bpy.context.selected_objects[0]
bpy.context.view_layer.objects.active = obj
bpy.ops.object.mode_set(mode="EDIT")
bpy.ops.uv.diskify_unwrap(pipeline="segment", method="mvc", padding=4, resolution=1024)
bpy.ops.object.mode_set(mode="OBJECT")
bpy.ops.object.shade_smooth()

# A color-grid texture through the Diskify UV map.
image = bpy.data.images.new("grid", 1024, 1024)
image.generated_type = "COLOR_GRID"
material = bpy.data.materials.new("grid")
material.use_nodes = True
tex = material.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = image
material.node_tree.links.new(tex.outputs["Color"],
                             material.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
obj.data.materials.append(material)

scene = bpy.context.scene
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.shading.light = "STUDIO"
scene.display.shading.color_type = "TEXTURE"
scene.display.shading.show_cavity = False
scene.render.resolution_x = scene.render.resolution_y = 800
scene.render.film_transparent = False
scene.world = bpy.data.worlds.new("w") if scene.world is None else scene.world
bpy.ops.object.camera_add()
camera = bpy.context.object
scene.camera = camera
camera.data.type = "ORTHO"
# Fit the view: look at the mesh's bounding box from the front-left, slightly above.
corners = np.array([obj.matrix_world @ __import__("mathutils").Vector(c) for c in obj.bound_box])
center = corners.mean(axis=0)
size = np.linalg.norm(corners.max(axis=0) - corners.min(axis=0))
direction = np.array([0.75, 1.0, 0.4])
direction /= np.linalg.norm(direction)
camera.location = center + direction * size * 2
camera.data.ortho_scale = size * 0.95
track = camera.constraints.new("TRACK_TO")
empty = bpy.data.objects.new("target", None)
bpy.context.collection.objects.link(empty)
empty.location = center
track.target = empty
render_path = str(work / "render.png")
scene.render.filepath = render_path
bpy.ops.render.render(write_still=True)

# The UV layout of the Diskify map, drawn here from the UV map (Blender's own Export UV Layout
# needs a GPU context, which background mode lacks): edges grey, seams red, on white.
mesh = obj.data
uv = np.empty(len(mesh.loops) * 2)
mesh.uv_layers.active.data.foreach_get("uv", uv)
uv = uv.reshape(-1, 2)
start = np.empty(len(mesh.polygons), dtype=np.int64)
total = np.empty(len(mesh.polygons), dtype=np.int64)
mesh.polygons.foreach_get("loop_start", start)
mesh.polygons.foreach_get("loop_total", total)
loop_edge = np.empty(len(mesh.loops), dtype=np.int64)
mesh.loops.foreach_get("edge_index", loop_edge)
seam = np.empty(len(mesh.edges), dtype=bool)
mesh.edges.foreach_get("use_seam", seam)
k = np.arange(len(mesh.loops)) - np.repeat(start, total)
nxt = np.repeat(start, total) + (k + 1) % np.repeat(total, total)
side = 800
layout = np.ones((side, side, 4), dtype=np.float32)
t = np.linspace(0.0, 1.0, 24)[None, :, None]
for mask, color in ((~seam[loop_edge], (0.55, 0.55, 0.55, 1)), (seam[loop_edge], (0.85, 0.1, 0.1, 1))):
    a_, b_ = uv[mask][:, None, :], uv[nxt[mask]][:, None, :]
    p = (a_ + (b_ - a_) * t).reshape(-1, 2)
    x = np.clip((p[:, 0] * (side - 1)).round().astype(int), 0, side - 1)
    y = np.clip((p[:, 1] * (side - 1)).round().astype(int), 0, side - 1)
    layout[y, x] = color  # image rows go up from the bottom, as v does
layout[[0, -1], :] = layout[:, [0, -1]] = (0, 0, 0, 1)


def pixels(path):
    img = bpy.data.images.load(path)
    a = np.empty(img.size[0] * img.size[1] * 4, dtype=np.float32)
    img.pixels.foreach_get(a)
    return a.reshape(img.size[1], img.size[0], 4)


left, right = pixels(render_path), layout
border = np.zeros((800, 4, 4), dtype=np.float32)
border[..., 3] = 1
both = np.concatenate([left, border, right], axis=1)
out = bpy.data.images.new("out", both.shape[1], both.shape[0])
out.pixels.foreach_set(both.ravel())
out.filepath_raw = out_path
out.file_format = "PNG"
out.save()
print("wrote", out_path)
