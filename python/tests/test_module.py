"""The Python module: arrays in and out, the same results as the command-line tools, hostile
input, threads."""

import json
import os
import subprocess
import threading

import numpy as np
import pytest

import diskify
from diskify import _diskify
from conftest import SPOT, grid, shared_meshes, shared_or_spot, tetrahedron, torus


def run_quiet(tool, *args, **kwargs):
    return getattr(diskify, tool)(*args, quiet=True, **kwargs)


def read_obj_uvs(path):
    """vt rows and per-triangle vt indices (0-based) of an OBJ, parsed here independently."""
    uvs, corners = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("vt "):
                uvs.append([float(x) for x in line.split()[1:3]])
            elif line.startswith("f "):
                corners.append([int(c.split("/")[1]) - 1 for c in line.split()[1:]])
    return np.array(uvs), np.array(corners)


def edge_graph(edges):
    """(vertices, edges, components) of an edge list."""
    parent = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in edges:
        parent[find(a)] = find(b)
    vertices = set(np.asarray(edges).ravel().tolist())
    return len(vertices), len(edges), len({find(v) for v in vertices})


def check_result(r, V, F_triangles):
    """Invariants of every result: shapes, dtypes, the per-corner uv, [0,1]^2, charts."""
    m = len(F_triangles)
    assert r.triangles.shape == (m, 3) and r.triangles.dtype == np.int32
    np.testing.assert_array_equal(r.triangles, F_triangles)
    assert r.uv_index.shape == (m, 3) and r.uv_index.dtype == np.int32
    assert r.uv.shape == (m, 3, 2) and r.uv.dtype == np.float64
    assert r.uvs.ndim == 2 and r.uvs.shape[1] == 2
    np.testing.assert_array_equal(r.uv, r.uvs[r.uv_index])
    assert np.all(r.uvs >= 0) and np.all(r.uvs <= 1)
    assert r.chart.shape == (m,) and r.chart.min() >= 0
    assert set(np.unique(r.chart)) == set(range(r.charts))
    assert r.charts == r.report["parameterization"]["charts"]
    assert r.seams.ndim == 2 and r.seams.shape[1] == 2
    if len(r.seams):
        assert np.all(r.seams[:, 0] < r.seams[:, 1])
        assert [tuple(s) for s in r.seams] == sorted({tuple(s) for s in r.seams})
    metrics = diskify.evaluate(V, F_triangles, r.uvs, r.uv_index)
    assert not metrics["failed"] and not metrics["remeshed"]
    assert metrics["charts"] == r.charts and metrics["disk_charts"] == r.charts
    return metrics


# --- exact values on tiny meshes ----------------------------------------------------------------

def test_one_triangle():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float64)
    F = np.array([[0, 1, 2]])
    for tool in ("segment", "cut"):
        r = run_quiet(tool, V, F)
        check_result(r, V, F)
        assert r.charts == 1 and len(r.uvs) == 3 and len(r.seams) == 0
        np.testing.assert_array_equal(r.face, [0])
        assert r.report["input"] is None and r.report["outputs"] == {}
        assert r.vertices is V  # not copied


def test_disk_is_not_cut():
    V, F = grid(4, 3)
    r = run_quiet("cut", V, F)
    check_result(r, V, F)
    assert r.charts == 1 and len(r.seams) == 0
    assert r.report["cut"]["cut_edges"] == 0


def test_closed_genus0_cut_is_a_tree():
    V, F = tetrahedron()
    r = run_quiet("cut", V, F)
    check_result(r, V, F)
    vertices, edges, components = edge_graph(r.seams)
    assert r.charts == 1 and components == 1 and edges == vertices - 1 and edges >= 2
    assert edges == r.report["cut"]["cut_edges"]


def test_torus_cut_has_betti_number_two():
    V, F = torus()
    r = run_quiet("cut", V, F)
    check_result(r, V, F)
    vertices, edges, components = edge_graph(r.seams)
    assert r.charts == 1 and components == 1 and edges - vertices + 1 == 2


def test_segment_seams_are_chart_boundaries():
    V, F = torus(16, 10)
    r = run_quiet("segment", V, F)
    check_result(r, V, F)
    assert r.charts >= 2
    # An interior edge is a seam exactly when its two triangles are in different charts (the
    # segmentation does not cut inside a chart).
    sides = {}
    for t, tri in enumerate(F):
        for k in range(3):
            a, b = sorted((int(tri[k]), int(tri[(k + 1) % 3])))
            sides.setdefault((a, b), []).append(int(r.chart[t]))
    expected = sorted(e for e, c in sides.items() if len(set(c)) > 1)
    assert [tuple(s) for s in r.seams.tolist()] == expected


def test_polygons_fan_rule():
    Vq, Fq = grid(3, 2, quads=True)
    fan = np.array([[q[0], q[i], q[i + 1]] for q in Fq for i in (1, 2)])
    results = [run_quiet("segment", Vq, F) for F in (Fq, Fq.astype(np.uint16), Fq.tolist(),
                                                     [tuple(q) for q in Fq])]
    for r in results:
        check_result(r, Vq, fan)
        np.testing.assert_array_equal(r.face, np.repeat(np.arange(len(Fq)), 2))
        np.testing.assert_array_equal(r.uv, results[0].uv)
    assert results[0].report["repair"]["polygons_triangulated"] == len(Fq)


def test_mixed_polygons_and_skipped_faces():
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0], [0, 1, 0], [1, 2, 0]],
                 dtype=float)
    F = [[0, 1, 4, 5], [1, 2, 3, 4], [5, 4, 3, 6], [0, 1], [1, 1, 2]]
    r = run_quiet("segment", V, F)
    assert r.report["repair"]["skipped_small_faces"] == 1
    assert r.report["repair"]["skipped_repeated_index_faces"] == 1
    np.testing.assert_array_equal(r.face, [0, 0, 1, 1, 2, 2, 4])
    # The skipped face's triangle sits on the vts of a real chart (issue 13): each corner has
    # the UV its vertex has in a kept triangle of that chart, so it is no UV island of its own.
    assert np.all(r.chart >= 0)
    kept = np.flatnonzero(r.chart[:-1] == r.chart[-1])
    for corner, v in enumerate(r.triangles[-1]):
        where = [(t, k) for t in kept for k in range(3) if r.triangles[t][k] == v]
        assert where and any(np.array_equal(r.uv[-1][corner], r.uv[t][k]) for t, k in where)


# --- round trips with trimesh-style arrays ------------------------------------------------------

def test_round_trip_trimesh_style(tmp_path):
    V, F = diskify.read(SPOT)
    assert V.dtype == np.float64 and V.shape == (2930, 3) and F.shape == (5856, 3)
    V, F = np.ascontiguousarray(V), F.astype(np.int64)  # what trimesh.Trimesh holds
    r = run_quiet("segment", V, F, param="mvc", padding=2)
    metrics = check_result(r, V, F)
    assert metrics["flipped_faces"] == 0  # mvc on a convex boundary
    assert r.report["parameterization"]["method"] == "mvc"
    assert r.report["packing"]["padding"] == 2
    diskify.write(tmp_path / "spot.obj", r)
    V2, F2 = diskify.read(tmp_path / "spot.obj")
    np.testing.assert_array_equal(V2, V)
    np.testing.assert_array_equal(F2, F)
    uvs, corners = read_obj_uvs(tmp_path / "spot.obj")
    np.testing.assert_array_equal(uvs[corners], r.uv)  # shortest round-trip text: exact
    for ext in ("glb", "gltf", "ply"):
        diskify.write(tmp_path / f"spot.{ext}", r)
        assert (tmp_path / f"spot.{ext}").stat().st_size > 0
    # Non-contiguous and other dtypes give the same result.
    r2 = run_quiet("segment", np.asfortranarray(V), F[:, :].astype(np.int32)[::1],
                   param="mvc", padding=2)
    np.testing.assert_array_equal(r2.uv, r.uv)
    r3 = run_quiet("segment", V.tolist(), F.tolist(), param="mvc", padding=2)
    np.testing.assert_array_equal(r3.uv, r.uv)


def test_report_has_the_tools_keys(tmp_path, tools_dir):
    for tool in ("segment", "cut"):
        out = tmp_path / f"cli_{tool}.obj"
        subprocess.run([str(tools_dir / f"diskify-{tool}"), str(SPOT), "-q", "-o", str(out),
                        "--metrics"], check=True)
        cli = json.loads(out.with_suffix(".json").read_text())
        r = run_quiet(tool, *diskify.read(SPOT), metrics=True)

        def keys(d, prefix=""):
            return {prefix + k for k in d} | {x for k, v in d.items() if isinstance(v, dict)
                                              and k != "outputs" for x in keys(v, prefix + k + ".")}
        # "write" is timed when files are written: the tool always writes, the module on
        # request (output=, report=, layout=, ...).
        assert keys(r.report) == keys(cli) - {"seconds.write"}
        written = run_quiet(tool, *diskify.read(SPOT), output=tmp_path / "m.obj", metrics=True)
        assert list(written.report["seconds"]) == list(cli["seconds"])
        for key in cli:
            if key not in ("seconds", "input", "outputs", "huge_pages"):
                assert r.report[key] == cli[key], key


def test_options_follow_the_tools(tools_dir):
    """Every option of the tools' --help is a keyword argument, with the same default."""
    for tool in ("segment", "cut"):
        help_text = subprocess.run([str(tools_dir / f"diskify-{tool}"), "--help"], check=True,
                                   capture_output=True, text=True).stdout
        names = {o["name"] for o in diskify.options(tool)}
        for line in help_text.splitlines():
            word = line.strip().split(" ")[0].split(",")[-1]
            if word.startswith("--") and word != "--help":
                assert word[2:].replace("-", "_") in names, word
        for o in diskify.options(tool):
            if o["default"]:
                assert f"={o['default']}" in help_text, o
    assert {"weight", "no_prune"} <= {o["name"] for o in diskify.options("cut")}
    assert "weight" not in {o["name"] for o in diskify.options("segment")}


# --- the same result as the command-line tools --------------------------------------------------

SAME_AS_CLI = ["spot.obj", "fertility.off", "beast_quads.obj", "moebius.obj",
               "cube_degenerated.obj", "truck.obj", "multiComp.obj", "punctured-torus.obj",
               "tray_bottom.stl", "plane_holes.obj", "rangemap_lato000.ply"]


def without_seconds(path):
    """The report without what describes the process rather than the result: its seconds, and
    whether its malloc used huge pages (the tools re-execute themselves with them, the module
    runs in the interpreter's process)."""
    report = json.loads(path.read_text())
    report.pop("seconds")
    report.pop("huge_pages")
    return report


@pytest.mark.parametrize("mesh", shared_or_spot(SAME_AS_CLI), ids=lambda p: p.name)
@pytest.mark.parametrize("tool,options", [("segment", []), ("cut", ["--param", "mvc"])])
def test_same_as_cli(mesh, tool, options, tmp_path, tools_dir):
    cli = tmp_path / "cli" / "out.obj"
    subprocess.run([str(tools_dir / f"diskify-{tool}"), str(mesh), "-q", "-o", str(cli),
                    "--seed", "3"] + options, check=True)
    kwargs = dict(seed=3, param="mvc") if options else dict(seed=3)
    # From a file, writing the tool's files: the same files, byte for byte.
    mod = tmp_path / "mod" / "out.obj"
    run_quiet(tool, mesh, output=mod, **kwargs)
    files = sorted(p.name for p in cli.parent.iterdir())
    assert files == sorted(p.name for p in mod.parent.iterdir())
    for name in files:
        if name.endswith(".json"):
            a, b = without_seconds(cli.parent / name), without_seconds(mod.parent / name)
            assert a.pop("outputs") != b.pop("outputs")  # the paths differ: cli/ and mod/
            assert a == b
        else:
            assert (cli.parent / name).read_bytes() == (mod.parent / name).read_bytes(), name
    # From arrays: the same UVs to the bit.
    V, F = diskify.read(mesh)
    r = run_quiet(tool, V, F, **kwargs)
    uvs, corners = read_obj_uvs(cli)
    assert np.array_equal(uvs[corners], r.uv)
    diskify.write(tmp_path / "arrays.obj", r)
    assert (tmp_path / "arrays.obj").read_bytes() == cli.read_bytes()


# --- hostile input ------------------------------------------------------------------------------

def good():
    return grid(2, 2)


def with_value(F, row, value, dtype=np.int64):
    F = F.astype(dtype)
    F[row, 1] = value
    return F


V0, F0 = good()
NAN_V = V0.copy()
NAN_V[3, 1] = np.nan
INF_V = V0.copy()
INF_V[0, 2] = -np.inf

HOSTILE = {
    "nan vertex": (NAN_V, F0, "vertex 3 has a non-finite coordinate"),
    "inf vertex": (INF_V, F0, "vertex 0 has a non-finite coordinate"),
    "V 2 columns": (V0[:, :2], F0, "V: expected shape (n, 3)"),
    "V 3-D": (V0[:, :, None], F0, "V: expected shape (n, 3)"),
    "V 1-D": (V0.ravel(), F0, "V: expected shape (n, 3)"),
    "V empty": (np.zeros((0, 3)), F0, "V: no vertices"),
    "V strings": (np.array([["a", "b", "c"]] * 9), F0, "V: expected an array of numbers"),
    "V complex": (V0.astype(complex), F0, "V: expected an array of numbers"),
    "V objects": (np.array([[None] * 3] * 9, dtype=object), F0, "expected an array of numbers"),
    "V ragged": ([[0, 0, 0], [1, 0]], F0, "V: expected a numpy array"),
    "V None": (None, F0, "V: expected"),
    "F empty": (V0, np.zeros((0, 3), dtype=np.int64), "F: no faces"),
    "F empty list": (V0, [], "F: no faces"),
    "F float": (V0, F0.astype(np.float64), "F: expected integer vertex indices"),
    "F bool": (V0, F0.astype(bool), "F: expected integer vertex indices"),
    "F 1-D": (V0, F0.ravel(), "F: expected shape"),
    "F negative": (V0, with_value(F0, 2, -1), "F: face 2 has a negative vertex index (-1)"),
    "F out of range": (V0, with_value(F0, 5, 9), "F: face 5 references vertex 9, but V has 9"),
    "F huge": (V0, with_value(F0, 1, 2**40), "references vertex 1099511627776"),
    "F int64 min": (V0, with_value(F0, 1, np.iinfo(np.int64).min),
                    "negative vertex index (-9223372036854775808)"),
    "F uint64 max": (V0, with_value(F0, 0, np.iinfo(np.uint64).max, np.uint64),
                     "references vertex 18446744073709551615"),
    "F list negative": (V0, [[0, 1, -5]], "negative vertex index (-5)"),
    "F list huge": (V0, [[0, 1, 10**30]], "references vertex 1000000000000000000000000000000"),
    "F list float": (V0, [[0, 1, 2.0]], "face 0 corner 2 is not an integer (2.0)"),
    "F list bool": (V0, [[0, True, 2]], "is not an integer (True)"),
    "F list str": (V0, [[0, 1, "2"]], "is not an integer ('2')"),
    "F list of str": (V0, ["abc"], "face 0 is not a sequence"),
    "F list of int": (V0, [1, 2, 3], "face 0 is not a sequence"),
    "F str": (V0, "faces", "F: expected"),
    "F number": (V0, 7, "F: expected"),
    "F 2 corners": (V0, F0[:, :2], "no usable faces"),
    "F repeated": (V0, np.array([[1, 1, 2]]), "no usable faces"),
}


@pytest.mark.parametrize("name", list(HOSTILE))
@pytest.mark.parametrize("tool", ["segment", "cut"])
def test_hostile_arrays_raise(name, tool):
    V, F, message = HOSTILE[name]
    with pytest.raises(diskify.Error, match=message.replace("(", r"\(").replace(")", r"\)")) as e:
        run_quiet(tool, V, F)
    assert isinstance(e.value, ValueError) and e.value.code == "invalid input"


def test_hostile_evaluate_and_write(tmp_path):
    V, F = good()
    r = run_quiet("segment", V, F)
    bad = r.uv_index.copy()
    bad[0, 0] = len(r.uvs)
    with pytest.raises(diskify.Error, match="uv_index: triangle 0 references uv"):
        diskify.evaluate(V, F, r.uvs, bad)
    with pytest.raises(diskify.Error, match=r"uv_index: 3 rows for 8 triangles"):
        diskify.evaluate(V, F, r.uvs, r.uv_index[:3])
    with pytest.raises(diskify.Error, match="uvs: expected shape"):
        diskify.evaluate(V, F, r.uvs[:, :1], r.uv_index)
    # Non-finite UVs are a failed evaluation (a result), as diskify-eval says.
    nan_uvs = r.uvs.copy()
    nan_uvs[0] = np.nan
    assert diskify.evaluate(V, F, nan_uvs, r.uv_index)["failed"]
    r.triangles = r.triangles.copy()
    r.triangles[0, 0] = 100
    with pytest.raises(diskify.Error, match="triangles: triangle 0 references vertex 100"):
        diskify.write(tmp_path / "x.obj", r)
    r = run_quiet("segment", V, F)
    with pytest.raises(diskify.Error, match="x.txt"):
        diskify.write(tmp_path / "x.txt", r)
    assert not (tmp_path / "x.txt").exists()


def test_bad_files_and_options(tmp_path):
    (tmp_path / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(diskify.Error) as e:
        diskify.read(tmp_path / "broken.obj")
    assert "broken.obj" in str(e.value)
    with pytest.raises(diskify.Error, match="missing.obj"):
        run_quiet("segment", tmp_path / "missing.obj")
    V, F = good()
    cases = {
        dict(param="xx").__repr__(): ("--param: xx not in", dict(param="xx")),
        "padding": ("--padding: Value 5000 not in range", dict(padding=5000)),
        "flag": ("--no-merge: expected True or False", dict(no_merge="yes")),
        "bool value": ("--seed: expected a value", dict(seed=True)),
        "refine": ("--refine-samples: must be at least 2", dict(refine_samples=1)),
        "samples": ("--samples: expected 'auto' or a positive integer", dict(samples="x")),
        "type": ("--padding: expected a number or a string", dict(padding=[1])),
    }
    for message, kwargs in cases.values():
        with pytest.raises(diskify.Error, match=message) as e:
            run_quiet("segment", V, F, **kwargs)
        assert e.value.code == "invalid option"
    with pytest.raises(TypeError, match="unexpected keyword argument 'weight'"):
        run_quiet("segment", V, F, weight="length")
    with pytest.raises(TypeError):
        diskify.segment(V)


def test_writes_files_only_when_asked(tmp_path, monkeypatch):
    V, F = good()
    monkeypatch.chdir(tmp_path)
    run_quiet("segment", V, F, layout=tmp_path / "pics" / "layout.png")
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file()) == ["layout.png"]
    r = run_quiet("cut", V, F, report=tmp_path / "r" / "report.json")
    assert json.loads((tmp_path / "r" / "report.json").read_text())["tool"] == "diskify-cut"
    assert r.report["input"] is None


def test_cancelled_before_it_starts(tmp_path):
    cancel = _diskify.Cancel()
    cancel.cancel()
    with pytest.raises(diskify.Cancelled):
        diskify._run("segment", SPOT, None, dict(quiet=True, output=tmp_path / "x.obj"), cancel)
    assert list(tmp_path.iterdir()) == []


# --- threads ------------------------------------------------------------------------------------

def test_two_threads_run_two_meshes_at_once():
    meshes = [diskify.read(SPOT), torus(120, 80)]
    expected = [run_quiet("cut", V, F).uv for V, F in meshes]
    barrier = threading.Barrier(2)
    results, errors = [None, None], []

    def work(i):
        try:
            barrier.wait(timeout=60)
            results[i] = run_quiet("cut", *meshes[i]).uv
        except Exception as e:  # reported below
            errors.append(e)

    _diskify.running_peak(reset=True)
    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=600)
    assert not errors
    # Both were inside the library at the same time: the GIL was released.
    assert _diskify.running_peak() == 2
    for got, want in zip(results, expected):
        np.testing.assert_array_equal(got, want)


def test_threads_read_and_repair_at_once(tmp_path):
    """PLY reading and repair silence OpenMesh by swapping std::cerr's buffer: many threads
    doing it at once must neither crash nor mix up their results."""
    V, F = diskify.read(SPOT)
    r = run_quiet("segment", V, F)
    diskify.write(tmp_path / "spot.ply", r)
    expected = run_quiet("segment", tmp_path / "spot.ply", pack="grid").uv
    errors = []

    def work():
        try:
            for _ in range(8):
                got = run_quiet("segment", tmp_path / "spot.ply", pack="grid").uv
                assert np.array_equal(got, expected)
        except Exception as e:
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=600)
    assert not errors


def test_errors_in_threads_are_exceptions():
    errors = []

    def work():
        try:
            run_quiet("segment", V0, with_value(F0, 0, 99))
        except diskify.Error as e:
            errors.append(str(e))

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert errors == ["F: face 0 references vertex 99, but V has 9 vertices"] * 4


@pytest.mark.skipif(shared_meshes() is None, reason="DISKIFY_SHARED_MESHES not set")
def test_every_shared_mesh_gives_disks():
    """Every shared mesh through the module from arrays: disks in [0,1]^2, polygons included."""
    manifest = (shared_meshes() / "MANIFEST.tsv").read_text().splitlines()[1:]
    for row in manifest:
        name = row.split("\t")[1]
        V, F = diskify.read(shared_meshes() / name)
        r = run_quiet("segment", V, F)
        assert np.all(r.uvs >= 0) and np.all(r.uvs <= 1), name
        valid = r.chart >= 0
        assert set(np.unique(r.chart[valid])) == set(range(r.charts)), name
