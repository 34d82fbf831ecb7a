"""The Blender add-on in a real Blender, headless:

    blender -b --factory-startup --python-exit-code 1 -P tests/blender/test_addon.py

Installs the add-on's zip (DISKIFY_ADDON_ZIP, default build/blender/diskify_unwrap.zip) into a
temporary user scripts folder, enables it, imports meshes (data/spot.obj, and shared meshes when
DISKIFY_SHARED_MESHES is set), runs UV > Diskify Unwrap (segment and cut) and checks the UV
map: every corner in [0,1]^2, the vertices and faces untouched, the chart count (UV islands
counted here) and the seams equal to the module's on the same arrays; then exports OBJ and
scores it with diskify-eval (DISKIFY_TOOLS_DIR). Any failure raises: exit status 1.
"""

import json
import os
import pathlib
import subprocess
import sys
import tempfile

import bpy
import numpy as np

SOURCE = pathlib.Path(os.environ.get("DISKIFY_SOURCE_DIR",
                                     pathlib.Path(__file__).resolve().parents[2]))
ZIP = pathlib.Path(os.environ.get("DISKIFY_ADDON_ZIP",
                                  SOURCE / "build" / "blender" / "diskify_unwrap.zip"))
TOOLS = pathlib.Path(os.environ.get("DISKIFY_TOOLS_DIR", SOURCE / "build" / "tools"))
WORK = pathlib.Path(tempfile.mkdtemp(prefix="diskify-blender-"))


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def install_addon():
    check(ZIP.is_file(), f"{ZIP}: build it with cmake --build build --target blender-addon")
    os.environ["BLENDER_USER_SCRIPTS"] = str(WORK / "scripts")  # keep the user's folder clean
    bpy.ops.preferences.addon_install(filepath=str(ZIP), overwrite=True)
    installed = pathlib.Path(bpy.utils.user_resource("SCRIPTS", path="addons")) / "diskify_unwrap"
    check(installed.is_dir() and str(installed).startswith(str(WORK)), f"installed at {installed}")
    bpy.ops.preferences.addon_enable(module="diskify_unwrap")
    import diskify_unwrap
    module = diskify_unwrap.load_diskify()
    check(pathlib.Path(module.__file__).parent == installed / "diskify",
          f"the module came from {module.__file__}, not the add-on's folder")
    check(hasattr(bpy.types, "UV_OT_diskify_unwrap"), "operator not registered")
    check(any(getattr(f, "__name__", "") == "menu_func"
              for f in bpy.types.VIEW3D_MT_uv_map._dyn_ui_initialize()), "not in the UV menu")
    return diskify_unwrap, module


def import_obj(path):
    bpy.ops.object.select_all(action="DESELECT")
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    bpy.ops.wm.obj_import(filepath=str(path))
    obj = bpy.context.selected_objects[0]
    bpy.context.view_layer.objects.active = obj
    return obj


def snapshot(mesh):
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    loops = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loops)
    return co, loops


def uv_islands(mesh, uv):
    """Faces joined across an edge whose two ends have the same UVs on both sides."""
    parent = list(range(len(mesh.polygons)))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    sides = {}
    for p in mesh.polygons:
        n, s = p.loop_total, p.loop_start
        for k in range(n):
            a, b = mesh.loops[s + k].vertex_index, mesh.loops[s + (k + 1) % n].vertex_index
            key = (min(a, b), max(a, b))
            ua, ub = tuple(uv[s + k]), tuple(uv[s + (k + 1) % n])
            side = (ua, ub) if a < b else (ub, ua)
            for q, other in sides.get(key, []):
                if other == side:
                    parent[find(p.index)] = find(q)
            sides.setdefault(key, []).append((p.index, side))
    return len({find(i) for i in range(len(parent))})


def run_case(addon, module, path, pipeline, exact):
    obj = import_obj(path)
    mesh = obj.data
    before = snapshot(mesh)
    layers_before = len(mesh.uv_layers)
    V, F, start, total = addon.mesh_arrays(mesh)
    expected = (module.cut if pipeline == "cut" else module.segment)(
        V, F, quiet=True, param="mvc", padding=2, resolution=1024, seed=1)

    bpy.ops.object.mode_set(mode="EDIT")
    result = bpy.ops.uv.diskify_unwrap(pipeline=pipeline, method="mvc", padding=2,
                                       resolution=1024, seed=1, uv_map="NEW", uv_name="Diskify")
    check(result == {"FINISHED"}, f"{path.name} {pipeline}: operator returned {result}")
    bpy.ops.object.mode_set(mode="OBJECT")

    after = snapshot(mesh)
    check(np.array_equal(before[0], after[0]) and np.array_equal(before[1], after[1]),
          "vertices or faces changed")
    check(len(mesh.uv_layers) == layers_before + 1 and mesh.uv_layers.active.name == "Diskify",
          "no new active UV map named Diskify")
    uv = np.empty(len(mesh.loops) * 2)
    mesh.uv_layers.active.data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 2)
    # Blender stores UVs as float32.
    check(np.all(uv >= 0) and np.all(uv <= 1), "a UV outside [0,1]^2")
    want, crossed = addon.loop_uvs(expected, start, total)
    check(np.array_equal(uv, want.astype(np.float32)), "UVs differ from the module's")
    seams = np.empty(len(mesh.edges), dtype=bool)
    mesh.edges.foreach_get("use_seam", seams)
    check(np.array_equal(seams, addon.seam_mask(mesh, expected.seams)),
          "seams differ from the module's")
    if crossed == 0:
        # Each polygon on one chart: every Diskify seam is a Blender edge.
        check(seams.sum() == len(expected.seams), "a module seam is not an edge of the mesh")
    islands = uv_islands(mesh, uv)
    if exact:
        check(islands == expected.charts, f"{islands} UV islands, the module has "
              f"{expected.charts} charts")
    print(f"[test_addon] {path.name} {pipeline}: {expected.charts} charts, {islands} islands, "
          f"{int(seams.sum())} seams, {crossed} n-gons crossed by a seam")

    # OBJ export, scored by diskify-eval against the imported mesh.
    out = WORK / f"{path.stem}_{pipeline}.obj"
    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    bpy.ops.wm.obj_export(filepath=str(out), export_selected_objects=True, export_uv=True,
                          export_normals=False, export_materials=False,
                          apply_modifiers=False, forward_axis="Y", up_axis="Z")
    source = WORK / f"{path.stem}_source.obj"
    with open(source, "w") as f:
        f.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in before[0].reshape(-1, 3))
        f.writelines("f " + " ".join(str(v + 1) for v in before[1][s:s + t]) + "\n"
                     for s, t in zip(start.tolist(), total.tolist()))
    report = WORK / f"{path.stem}_{pipeline}.json"
    subprocess.run([str(TOOLS / "diskify-eval"), str(source), str(out), "--json", str(report),
                    "-q"], check=True)
    metrics = json.loads(report.read_text())["metrics"]
    check(not metrics["failed"], f"diskify-eval: {metrics['failure_reason']}")
    if exact:
        check(metrics["charts"] == expected.charts and metrics["disk_charts"] == expected.charts,
              f"diskify-eval counts {metrics['charts']} charts, {metrics['disk_charts']} disks")
    check(metrics["utilization"] > 0.3, f"utilization {metrics['utilization']}")


def main():
    addon, module = install_addon()
    cases = [(SOURCE / "data" / "spot.obj", True)]
    shared = os.environ.get("DISKIFY_SHARED_MESHES")
    if shared:
        # A genus-4 mesh and a quad mesh (n-gons: fan rule).
        cases += [(pathlib.Path(shared) / "fertility.off", True),
                  (pathlib.Path(shared) / "beast_quads.obj", False)]
    for path, exact in cases:
        if path.suffix != ".obj":
            V, F = module.read(path)  # Blender 3.4 imports no OFF: write it as OBJ
            obj_path = WORK / (path.stem + ".obj")
            with open(obj_path, "w") as f:
                f.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in V)
                f.writelines("f " + " ".join(str(v + 1) for v in face) + "\n" for face in F)
            path = obj_path
        for pipeline in ("segment", "cut"):
            run_case(addon, module, path, pipeline, exact)

    # Every selected mesh, packed together by Blender into one UV square.
    first = import_obj(SOURCE / "data" / "spot.obj")
    bpy.ops.wm.obj_import(filepath=str(SOURCE / "data" / "spot.obj"))
    second = bpy.context.selected_objects[0]
    first.select_set(True)
    bpy.context.view_layer.objects.active = first
    bpy.ops.object.mode_set(mode="EDIT")
    result = bpy.ops.uv.diskify_unwrap(pipeline="cut", pack="BLENDER", padding=8)
    check(result == {"FINISHED"}, f"two meshes: {result}")
    bpy.ops.object.mode_set(mode="OBJECT")
    boxes = []
    for obj in (first, second):
        check(obj.data.uv_layers.active.name == "Diskify", f"{obj.name}: no Diskify UV map")
        uv = np.empty(len(obj.data.loops) * 2)
        obj.data.uv_layers.active.data.foreach_get("uv", uv)
        uv = uv.reshape(-1, 2)
        check(np.all(uv >= 0) and np.all(uv <= 1), f"{obj.name}: a UV outside [0,1]^2")
        boxes.append((uv.min(axis=0), uv.max(axis=0)))
    # Shared UV space: the two meshes' charts side by side, not each over the whole square.
    (lo0, hi0), (lo1, hi1) = boxes
    overlap = np.maximum(0, np.minimum(hi0, hi1) - np.maximum(lo0, lo1)).prod()
    check(overlap < 0.05 * min((hi0 - lo0).prod(), (hi1 - lo1).prod()),
          f"the two meshes' UVs overlap: boxes {boxes}")
    print("[test_addon] two meshes packed into one UV space")

    # Errors go to the status bar (the operator's report), not a traceback.
    obj = import_obj(SOURCE / "data" / "spot.obj")
    co = np.empty(len(obj.data.vertices) * 3)
    obj.data.vertices.foreach_get("co", co)
    co[3] = np.nan  # vertex 1
    obj.data.vertices.foreach_set("co", co)
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        result = bpy.ops.uv.diskify_unwrap()
    except RuntimeError as e:  # how bpy.ops hands a script the operator's error report
        message = str(e)
    else:
        raise AssertionError(f"a run on a NaN vertex returned {result}")
    check(message.strip() == "Error: Diskify: V: vertex 1 has a non-finite coordinate "
          f"(nan, {co[4]:f}, {co[5]:f})", f"error report: {message!r}")
    check("Traceback" not in message, "a traceback instead of a report")
    check(bpy.context.mode == "EDIT_MESH", "left Edit Mode after an error")
    print("[test_addon] all checks passed")


try:
    main()
except Exception:
    import traceback
    traceback.print_exc()
    sys.exit(1)
