"""UV islands and winding of OBJ files as Blender sees them (BENCHMARKS.md, issue 13).

usage: blender -b --factory-startup --python scripts/blender-uv-islands.py -- FILE.obj ...

Per file: Blender's UV islands (bpy_extras.mesh_utils.mesh_linked_uv_islands), the islands of a
single face, the edges with two faces of opposite winding (not bmesh `is_contiguous`), and the
faces whose UV polygon winds clockwise relative to the face's own winding.
"""
import sys

import bmesh
import bpy
from bpy_extras import mesh_utils

for path in sys.argv[sys.argv.index("--") + 1:]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.obj_import(filepath=path)
    obj = [o for o in bpy.context.scene.objects if o.type == "MESH"][0]
    me = obj.data
    islands = mesh_utils.mesh_linked_uv_islands(me)
    bm = bmesh.new()
    bm.from_mesh(me)
    mixed = sum(1 for e in bm.edges if len(e.link_faces) == 2 and not e.is_contiguous)
    uv = bm.loops.layers.uv.active
    clockwise = 0
    for f in bm.faces:
        loops = list(f.loops)
        area = 0.0
        for i, loop in enumerate(loops):
            p, q = loop[uv].uv, loops[(i + 1) % len(loops)][uv].uv
            area += p.x * q.y - q.x * p.y
        clockwise += area < 0
    print(f"{path}: faces {len(me.polygons)}, UV islands {len(islands)} "
          f"({sum(1 for i in islands if len(i) == 1)} of one face), "
          f"edges of opposite winding {mixed}, clockwise UV faces {clockwise}")
