"""Diskify: cut any mesh into topological disks and unwrap it into a UV atlas.

    import diskify
    V, F = diskify.read("spot.obj")              # float64 (n, 3), int32 (m, 3) or polygons
    result = diskify.segment(V, F, param="mvc")  # or diskify.cut(V, F): one disk per component
    print(result.report["segmentation"]["regions"], result.uv.shape)
    diskify.write("spot_uv.obj", result)          # .obj .gltf .glb .ply

segment() and cut() run the pipeline of the command-line tools diskify-segment and diskify-cut
(the same code, options and report), with the GIL released. Their keyword arguments are the
tools' options, named without the dashes (--refine-samples -> refine_samples); see options().
"""

import json
import os
import shutil

import numpy as np

from . import _diskify
from ._diskify import Cancelled, Error

__all__ = ["Error", "Result", "cut", "evaluate", "options", "read", "segment", "write"]


class Result:
    """What segment() and cut() return.

    vertices  float64 (n, 3): the input vertices (V itself for arrays: not copied)
    triangles int32 (m, 3): the output triangles over those vertices, the input faces in order
              with polygons as their fan triangles (v0, vi, vi+1)
    face      int32 (m,): the input face each triangle comes from
    uvs       float64 (k, 2): the distinct texture coordinates, in [0, 1]^2
    uv_index  int32 (m, 3): per corner, its row of uvs
    uv        float64 (m, 3, 2): per corner, its texture coordinate (uvs[uv_index])
    chart     int32 (m,): per triangle, its chart (-1 for faces the repair skipped)
    seams     int32 (s, 2): the edges (i < j, sorted) whose two sides differ in UVs or chart
    report    dict: the tool's JSON report (the same keys, stage seconds under "seconds")
    """

    __slots__ = ("vertices", "triangles", "face", "uvs", "uv_index", "uv", "chart", "seams",
                 "report")

    def __init__(self, **fields):
        for name in self.__slots__:
            setattr(self, name, fields[name])

    @property
    def charts(self):
        """The number of charts."""
        return int(self.chart.max()) + 1 if self.chart.size else 0

    def __repr__(self):
        return (f"<diskify.Result {self.report.get('tool')}: {len(self.vertices)} vertices, "
                f"{len(self.triangles)} triangles, {self.charts} charts, {len(self.uvs)} uvs>")


def options(tool="segment"):
    """The keyword arguments of segment() (tool="segment") or cut() (tool="cut"): a list of
    dicts with "name", "flag" (True/False only), "default" (as the tool's --help shows it, ""
    when it shows none), "help" and "choices" (the values allowed, [] = any). They come from
    the tools' own option declarations."""
    return [dict(o, name=o["name"].replace("-", "_")) for o in _diskify.options(tool)]


def _invalid(message):
    error = Error(message)
    error.code = "invalid option"
    return error


def _arguments(tool, kwargs):
    """The tool's command-line arguments for keyword arguments: value options become
    ["--name", "value"], True flags ["--name"]; False flags and None values are left out (the
    tool's default). The tool's parser then checks every value."""
    table = {o["name"]: o for o in options(tool)}
    args = []
    for key, value in kwargs.items():
        option = table.get(key)
        if option is None:
            raise TypeError(f"{tool}() got an unexpected keyword argument '{key}'")
        if value is None:
            continue
        flag = "--" + key.replace("_", "-")
        if option["flag"]:
            if not isinstance(value, (bool, np.bool_)):
                raise _invalid(f"{flag}: expected True or False, got {value!r}")
            if value:
                args.append(flag)
            continue
        if isinstance(value, (bool, np.bool_)):
            raise _invalid(f"{flag}: expected a value, got {value!r}")
        if isinstance(value, np.integer):
            value = int(value)
        elif isinstance(value, np.floating):
            value = float(value)
        if isinstance(value, float):
            text = repr(value)  # shortest text that reads back as the same double
        elif isinstance(value, (int, str)):
            text = str(value)
        elif isinstance(value, os.PathLike):
            text = os.fspath(value)
        else:
            raise _invalid(f"{flag}: expected a number or a string, got {type(value).__name__}")
        args += [flag, text]
    return args


def _result(out, V):
    report = json.loads(out.pop("report"))
    if V is not None:
        out["vertices"] = V
    return Result(report=report, **out)


def _run(tool, V, F, kwargs, cancel=None):
    args = _arguments(tool, kwargs)
    if F is None and isinstance(V, (str, bytes, os.PathLike)):
        out = _diskify.run(tool, args, path=os.fsdecode(V), cancel=cancel)
        return _result(out, None)
    if F is None:
        raise TypeError(f"{tool}() needs V and F, or a file path")
    out = _diskify.run(tool, args, V=V, F=F, cancel=cancel)
    return _result(out, V if isinstance(V, np.ndarray) and V.dtype == np.float64 else
                   np.asarray(V, dtype=np.float64))


def segment(V, F=None, **options):
    """Disk charts (diskify-segment): segment into topological disks, unwrap, pack.

    V: float64 (n, 3) vertices; F: integer (m, k) faces or a list of polygons. Or segment(path)
    reads a mesh file (.obj .off .ply .stl) as the tool does (the report's "input" is the path).
    options: the tool's options, e.g. param="mvc", padding=2, seed=1, no_merge=True; with
    output="x.obj" (and report=...) the tool's files are written too. Returns a Result.
    Raises diskify.Error (a ValueError) with the tool's message for bad input or options."""
    return _run("segment", V, F, options)


def cut(V, F=None, **options):
    """One disk per connected component (diskify-cut): segment, cut along region boundaries
    (Algorithm 3), unwrap, pack. Arguments as segment(), plus weight= and no_prune=."""
    return _run("cut", V, F, options)


def read(path):
    """(V, F) of a mesh file (.obj .off .ply .stl) as the tools read it: V float64 (n, 3); F
    int32 (m, k) when every face has k corners, else a list of polygons (lists of ints)."""
    return _diskify.read(os.fspath(path))


def write(path, result):
    """Writes a Result in the format of the path's extension, as the tools do: .obj (the input's
    vertices and fan triangles plus per-corner vt), .gltf / .glb (glTF 2.0, vertices split at
    seams) or .ply (per-vertex s, t and a chart per face)."""
    _diskify.write(os.fspath(path), result.vertices, result.triangles, result.uvs,
                   result.uv_index, result.chart)


def evaluate(V, F, uvs, uv_index, overlap_resolution=1024):
    """The benchmark's metrics (as diskify-eval) of UVs for the mesh V, F: uvs (k, 2) and
    uv_index (t, 3), one row per fan triangle of F (-1 = a corner without a uv). Returns the
    dict of diskify-eval's "metrics" (charts, area_discrepancy, angle_discrepancy, flipped,
    overlap, utilization, ...)."""
    return json.loads(_diskify.evaluate(V, F, uvs, uv_index, overlap_resolution))


def tools_dir():
    """The folder of the diskify-segment and diskify-cut executables (diskify.batch --isolate):
    $DISKIFY_TOOLS_DIR, else the package's bin/, else the build tree's tools/, else PATH."""
    env = os.environ.get("DISKIFY_TOOLS_DIR")
    if env:
        return env
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bin")
    if os.path.isfile(os.path.join(here, "diskify-segment")):
        return here
    try:
        from ._build_tree import TOOLS_DIR
        if os.path.isfile(os.path.join(TOOLS_DIR, "diskify-segment")):
            return TOOLS_DIR
    except ImportError:
        pass
    found = shutil.which("diskify-segment")
    return os.path.dirname(found) if found else None
