"""Render smoke tests: shape, dtype, values that can be checked exactly, determinism."""
import numpy as np
import pytest

import boxwood as bw
from conftest import quad


def quad_camera():
    return bw.Camera(eye=(0.5, 0.5, 2.0), target=(0.5, 0.5, 0.0), fov=20.0)


def test_normals_and_depth_of_a_quad():
    scene = bw.Scene(*quad())
    img = bw.render(scene, width=16, height=12, spp=1, integrator="normals", camera=quad_camera())
    assert img.shape == (12, 16, 3) and img.dtype == np.float32 and img.flags.c_contiguous
    np.testing.assert_allclose(img[6, 8], [0, 0, 1], atol=1e-6)  # the square fills the view centre
    depth = bw.render(scene, width=16, height=12, spp=1, integrator="depth", camera=quad_camera())
    assert abs(depth[6, 8, 0] - 2.0) < 0.01
    wide = bw.render(scene, width=16, height=12, spp=1, integrator="depth",
                     camera=bw.Camera(eye=(0.5, 0.5, 2.0), target=(0.5, 0.5, 0.0), fov=120.0))
    assert wide[0, 0, 0] == 0.0 and wide[6, 8, 0] > 0  # a corner ray misses: black


def test_ao_is_a_fraction_and_deterministic_across_threads(bunny):
    a = bw.render(bunny, width=24, height=18, spp=4, integrator="ao", threads=1)
    b = bw.render(bunny, width=24, height=18, spp=4, integrator="ao", threads=2)
    assert a.shape == (18, 24, 3)
    assert np.all(a >= 0) and np.all(a <= 1) and a.max() > 0.3
    np.testing.assert_array_equal(a, b)
    c = bw.render(bunny, width=24, height=18, spp=4, integrator="ao", seed=9)
    assert not np.array_equal(a, c)


def test_path_and_heatmap_on_the_bunny(bunny):
    img = bw.render(bunny, width=20, height=16, spp=2, sampler="halton", integrator="path", max_depth=3)
    assert np.all(np.isfinite(img)) and img.max() > 0
    heat = bw.render(bunny, width=20, height=16, spp=1, integrator="heatmap")
    assert heat[8, 10, 0] > 1  # the bunny sits in the middle: nodes + triangles were counted


def test_render_option_errors(bunny):
    with pytest.raises(ValueError, match="max_depth"):
        bw.render(bunny, width=4, height=4, max_depth=0)
    with pytest.raises(ValueError, match="fov"):
        bw.render(bunny, width=4, height=4, camera=bw.Camera(fov=180))
    with pytest.raises(ValueError, match="camera.eye"):
        bw.render(bunny, width=4, height=4, camera=bw.Camera(eye=(0, 1)))
    with pytest.raises(ValueError, match="env"):
        bw.render(bunny, width=4, height=4, env=(-1, 0, 0))
    with pytest.raises(ValueError, match="focus"):
        bw.render(bunny, width=4, height=4, camera=bw.Camera(focus_surface="cube"))


def test_default_scene():
    scene = bw.default_scene()
    assert scene.triangle_count > 100_000
    assert scene.camera is None or isinstance(scene.camera, bw.Camera)


def test_ctrl_c_stops_a_render(bunny):
    """A KeyboardInterrupt (SIGINT) during a long render cancels it instead of waiting."""
    import _thread
    import threading
    import time
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        bw.render(bunny, width=2000, height=2000, spp=64, integrator="path")  # minutes if not stopped
    timer.cancel()
    assert time.perf_counter() - start < 30


def test_ctrl_c_stops_a_long_query(bunny):
    """The same for a batch of rays that would take minutes (brute force on the bunny)."""
    import _thread
    import threading
    import time
    from conftest import random_rays
    o, d = random_rays(bunny, 200_000, seed=2)
    bunny.build(accel="brute")
    try:
        timer = threading.Timer(0.5, _thread.interrupt_main)
        start = time.perf_counter()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            bunny.intersect(o, d)
        timer.cancel()
        assert time.perf_counter() - start < 30
    finally:
        bunny.build()
