"""Shared fixtures of the Python tests: where the sources, tools and shared meshes are, and small
meshes built in code."""

import os
import pathlib

import numpy as np
import pytest

import diskify

SOURCE_DIR = pathlib.Path(os.environ.get("DISKIFY_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
SPOT = SOURCE_DIR / "data" / "spot.obj"


def shared_meshes():
    """The folder of shared meshes (DISKIFY_SHARED_MESHES), or None."""
    folder = os.environ.get("DISKIFY_SHARED_MESHES")
    return pathlib.Path(folder) if folder and os.path.isdir(folder) else None


def shared_or_spot(names):
    """The shared meshes of `names` that exist, or spot alone on a plain clone."""
    folder = shared_meshes()
    if folder is None:
        return [SPOT]
    return [folder / n for n in names if (folder / n).is_file()]


@pytest.fixture(scope="session")
def tools_dir():
    found = diskify.tools_dir()
    assert found and os.path.isfile(os.path.join(found, "diskify-segment")), \
        "diskify-segment not found: build the tools (DISKIFY_TOOLS_DIR names their folder)"
    return pathlib.Path(found)


def grid(nx, ny, quads=False):
    """A flat (nx x ny)-cell grid in the z = 0 plane: V (n, 3), F triangles or quads (CCW)."""
    V = np.array([[x, y, 0.0] for y in range(ny + 1) for x in range(nx + 1)], dtype=np.float64)
    F = []
    for y in range(ny):
        for x in range(nx):
            a = y * (nx + 1) + x
            b, c, d = a + 1, a + nx + 2, a + nx + 1
            F += [[a, b, c, d]] if quads else [[a, b, c], [a, c, d]]
    return V, np.array(F, dtype=np.int64)


def torus(n=12, m=8, R=2.0, r=0.7):
    """A closed genus-1 torus of n x m quads, as triangles."""
    V = []
    for i in range(n):
        for j in range(m):
            u, v = 2 * np.pi * i / n, 2 * np.pi * j / m
            V.append([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u),
                      r * np.sin(v)])
    F = []
    for i in range(n):
        for j in range(m):
            a, b = i * m + j, ((i + 1) % n) * m + j
            c, d = ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
            F += [[a, b, c], [a, c, d]]
    return np.array(V), np.array(F, dtype=np.int64)


def tetrahedron():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int64)
    return V, F
