"""Shared fixtures for the Python suite. ctest runs it with PYTHONPATH=build/python and the paths
below in the environment (python/CMakeLists.txt); by hand:
    PYTHONPATH=build/python .venv/bin/python -m pytest tests/python
"""
import os
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENES = pathlib.Path(os.environ.get("BOXWOOD_SCENES_DIR", ROOT.parent / "shared" / "scenes"))
CLI = pathlib.Path(os.environ.get("BOXWOOD_CLI", ROOT / "build" / "bin" / "boxwood"))


@pytest.fixture(scope="session")
def bunny_path():
    path = SCENES / "stanford_bunny.obj"
    if not path.is_file():
        pytest.skip(f"{path} not found (set BOXWOOD_SCENES_DIR)")
    return path


@pytest.fixture(scope="session")
def bunny(bunny_path):
    import boxwood as bw
    return bw.load(bunny_path)


@pytest.fixture(scope="session")
def cli():
    if not CLI.is_file():
        pytest.skip(f"{CLI} not built (set BOXWOOD_CLI)")
    return CLI


def quad():
    """The unit square in z = 0 as two counter-clockwise triangles (normal +z)."""
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=np.float32)
    f = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32)
    return v, f


def random_rays(scene, n, seed=1):
    """Rays from points around the scene's bounding box towards random points inside it."""
    rng = np.random.default_rng(seed)
    lo, hi = (np.array(b, dtype=np.float64) for b in scene.bounds)
    center, extent = (lo + hi) / 2, (hi - lo)
    radius = np.linalg.norm(extent)
    dirs = rng.normal(size=(n, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    origins = center + dirs * radius
    targets = lo + rng.random((n, 3)) * extent
    return origins.astype(np.float32), (targets - origins).astype(np.float32)
