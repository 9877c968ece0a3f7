"""Packaging: the shipped stubs match the module, the names the library lists, the plot helpers."""
import json
import os
import pathlib

import numpy as np
import pytest

import boxwood as bw


def test_names_come_from_the_library():
    assert "bvh" in bw.accel_names() and "brute" in bw.accel_names()
    assert "binned-sah" in bw.bvh_builder_names()
    assert "ao" in bw.integrator_names() and "sobol" in bw.sampler_names()


def test_shipped_stubs_are_current():
    """python/boxwood/_boxwood.pyi must equal the stubs the build just generated with
    nanobind's stubgen (refresh: cp build/python/boxwood/_boxwood.pyi python/boxwood/)."""
    source = os.environ.get("BOXWOOD_SOURCE_DIR")
    generated = pathlib.Path(bw.__file__).parent / "_boxwood.pyi"
    if not source or not generated.is_file():
        pytest.skip("not running from a CMake build tree")
    shipped = pathlib.Path(source) / "python" / "boxwood" / "_boxwood.pyi"
    assert shipped.read_text() == generated.read_text(), \
        "python/boxwood/_boxwood.pyi is stale: cp build/python/boxwood/_boxwood.pyi python/boxwood/"


def test_plot_heatmap_and_bench():
    import matplotlib
    matplotlib.use("Agg")
    import boxwood.plot as bplot
    ax = bplot.heatmap(np.arange(12, dtype=np.float32).reshape(3, 4), title="cost")
    assert ax.get_title() == "cost" and ax.images[0].get_array().shape == (3, 4)
    ax = bplot.heatmap(np.ones((3, 4, 3), np.float32))  # an (H, W, 3) render: channel 0
    assert ax.images[0].get_array().shape == (3, 4)
    report = {"scene": "bunny.obj", "results": [
        {"system": "boxwood", "accel": "bvh", "builder": "binned-sah", "kernel": "single", "threads": 1,
         "build_ms": 10.0, "mrays_per_s": {"primary": 7.0, "shadow": 9.0}},
        {"system": "embree", "accel": "bvh", "builder": "embree", "kernel": "single", "threads": 1,
         "build_ms": 12.0, "mrays_per_s": {"primary": 8.0, "diffuse": 3.0}}]}
    ax = bplot.bench(report)
    heights = sorted(p.get_height() for p in ax.patches)
    assert heights == [3.0, 7.0, 8.0, 9.0]
    ax = bplot.bench(json.dumps(report), workloads=["primary"])
    assert sorted(p.get_height() for p in ax.patches) == [7.0, 8.0]
    with pytest.raises(ValueError, match="results"):
        bplot.bench({"nothing": 1})
    with pytest.raises(ValueError, match="shape"):
        bplot.heatmap(np.zeros(5))
