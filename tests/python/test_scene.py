"""Scene construction, queries, dtypes, shapes, errors and threads on small exact scenes."""
import math
import types

import numpy as np
import pytest

import boxwood as bw
from conftest import quad, random_rays


def down_rays(xy, z=1.0):
    """Rays straight down onto the quad from height z at the given (x, y) points."""
    xy = np.asarray(xy, dtype=np.float32)
    o = np.column_stack([xy, np.full(len(xy), z, np.float32)])
    d = np.tile(np.array([0, 0, -1], np.float32), (len(xy), 1))
    return o, d


def test_quad_hits_are_exact():
    scene = bw.Scene(*quad())
    o, d = down_rays([[0.75, 0.25], [0.25, 0.75], [2.0, 2.0]], z=2.0)
    hits = scene.intersect(o, d)
    assert hits.t.dtype == np.float32 and hits.prim.dtype == np.int32
    assert hits.t.shape == hits.prim.shape == hits.u.shape == hits.v.shape == (3,)
    np.testing.assert_array_equal(hits.t, [2.0, 2.0, np.inf])
    np.testing.assert_array_equal(hits.prim, [0, 1, -1])
    np.testing.assert_array_equal(hits.hit, [True, True, False])
    # Triangle 0 is (0,0,0), (1,0,0), (1,1,0): (0.75, 0.25) = 0.25*p0 + 0.5*p1 + 0.25*p2.
    np.testing.assert_allclose([hits.u[0], hits.v[0]], [0.5, 0.25], atol=1e-6)
    # Triangle 1 is (0,0,0), (1,1,0), (0,1,0): (0.25, 0.75) = 0.25*p0 + 0.25*p1 + 0.5*p2.
    np.testing.assert_allclose([hits.u[1], hits.v[1]], [0.25, 0.5], atol=1e-6)
    assert len(hits) == 3 and "hit=2" in repr(hits)


def test_normal_and_point_on_request():
    scene = bw.Scene(*quad())
    o, d = down_rays([[0.5, 0.2], [5.0, 5.0]], z=3.0)
    d = d * 2.0  # t is in units of |d|
    plain = scene.intersect(o, d)
    assert plain.normal is None and plain.point is None
    hits = scene.intersect(o, d, normal=True, point=True)
    np.testing.assert_array_equal(hits.t, [1.5, np.inf])
    np.testing.assert_allclose(hits.normal[0], [0, 0, 1], atol=1e-7)
    np.testing.assert_allclose(hits.point[0], [0.5, 0.2, 0.0], atol=1e-6)
    assert np.all(np.isnan(hits.normal[1])) and np.all(np.isnan(hits.point[1]))


def test_tmin_tmax_scalars_and_per_ray_arrays():
    scene = bw.Scene(*quad())
    o, d = down_rays([[0.5, 0.4]] * 4, z=1.0)
    np.testing.assert_array_equal(scene.intersect(o, d, tmax=0.5).prim, [-1] * 4)
    np.testing.assert_array_equal(scene.intersect(o, d, tmin=1.5).prim, [-1] * 4)
    np.testing.assert_array_equal(scene.intersect(o, d, tmin=1.0, tmax=1.0).prim, [0] * 4)
    tmin = np.array([0.0, 0.0, 1.2, 0.0])
    tmax = np.array([np.inf, 0.9, np.inf, 1.0])
    np.testing.assert_array_equal(scene.intersect(o, d, tmin, tmax).prim, [0, -1, -1, 0])
    np.testing.assert_array_equal(scene.occluded(o, d, tmin, tmax), [True, False, False, True])


def test_occluded_matches_intersect_on_the_bunny(bunny):
    o, d = random_rays(bunny, 4000, seed=3)
    hits = bunny.intersect(o, d)
    mask = bunny.occluded(o, d)
    assert mask.dtype == np.bool_ and mask.shape == (4000,)
    np.testing.assert_array_equal(mask, hits.prim >= 0)
    assert 0 < mask.sum() < 4000  # the rays do both
    # Cut every ray just before its hit: nothing may be found any more.
    short = np.where(hits.prim >= 0, hits.t * np.float32(0.999), np.float32(np.inf)).astype(np.float32)
    assert not np.any(bunny.occluded(o, d, tmax=short) & (hits.prim >= 0))


@pytest.mark.parametrize("vdtype", [np.float32, np.float64, np.int64])
@pytest.mark.parametrize("fdtype", [np.int32, np.int64, np.uint32, np.uint16])
def test_input_dtypes_give_the_same_hits(vdtype, fdtype):
    v, f = quad()
    scene = bw.Scene(v.astype(vdtype), f.astype(fdtype))
    o, d = down_rays([[0.75, 0.25], [0.25, 0.75]], z=2.0)
    for odtype in (np.float32, np.float64):
        hits = scene.intersect(o.astype(odtype), d.astype(odtype), tmin=np.float64(0), tmax=np.float32(5))
        np.testing.assert_array_equal(hits.prim, [0, 1])
        np.testing.assert_array_equal(hits.t, [2.0, 2.0])
    # Lists, Fortran order and strided views are converted too.
    hits = scene.intersect(o.tolist(), np.asfortranarray(d))
    np.testing.assert_array_equal(hits.prim, [0, 1])
    big = np.zeros((2, 6), np.float32)
    big[:, ::2] = o
    np.testing.assert_array_equal(scene.intersect(big[:, ::2], d).prim, [0, 1])


def test_contiguous_float32_is_not_copied():
    o = np.zeros((10, 3), np.float32)
    assert bw._points(o, "origins") is o
    assert bw._points(o[:5], "origins").base is o  # a contiguous slice is a view as well
    assert bw._points(o.astype(np.float64), "origins") is not o


def test_mesh_like_object_without_trimesh():
    v, f = quad()
    mesh = types.SimpleNamespace(vertices=v.astype(np.float64), faces=f.astype(np.int64))
    scene = bw.Scene(mesh)
    assert scene.triangle_count == 2 and len(scene) == 2
    o, d = down_rays([[0.5, 0.2]])
    np.testing.assert_array_equal(scene.intersect(o, d).prim, [0])
    img = bw.render(mesh, width=8, height=6, spp=1, integrator="normals", camera=bw.Camera(eye=(0.5, 0.5, 2), target=(0.5, 0.5, 0)))
    assert img.shape == (6, 8, 3)


def test_scene_properties_and_triangles():
    v, f = quad()
    scene = bw.Scene(v, f)
    assert scene.source == "arrays" and scene.camera is None
    lo, hi = scene.bounds
    np.testing.assert_array_equal(lo, [0, 0, 0])
    np.testing.assert_array_equal(hi, [1, 1, 0])
    np.testing.assert_array_equal(scene.triangles(), v[f])


def test_empty_batches_and_empty_scene():
    scene = bw.Scene(*quad())
    hits = scene.intersect(np.zeros((0, 3)), np.zeros((0, 3)))
    assert hits.t.shape == (0,) and scene.occluded(np.zeros((0, 3)), np.zeros((0, 3))).shape == (0,)
    empty = bw.Scene(np.zeros((0, 3)), np.zeros((0, 3), np.int32))
    o, d = down_rays([[0.5, 0.5]])
    np.testing.assert_array_equal(empty.intersect(o, d).prim, [-1])
    assert empty.stats()["triangles"] == 0


def test_stats_and_build():
    v, f = quad()
    scene = bw.Scene(v, f)
    st = scene.stats()  # builds the default on first use
    for key in ("triangles", "accel", "builder", "build_ms", "sah_cost", "nodes", "leaves", "max_depth", "bytes"):
        assert key in st
    assert st["triangles"] == 2 and st["accel"] == "bvh" and st["builder"] == "binned-sah"
    assert scene.build(accel="brute") is scene
    assert scene.stats()["accel"] == "brute"
    scene.build("bvh", "median-longest", leaf_size=1)
    st = scene.stats()
    assert st["builder"] == "median-longest" and st["leaf_size"] == 1 and st["leaves"] == 2


def test_tuning_options_reach_the_library(bunny):
    bunny.build(width=4, isa="scalar")
    st = bunny.stats()
    assert st["accel"] == "bvh" and st["width"] == 4 and st["isa"] == "scalar"
    bunny.build(width=2)
    assert bunny.stats()["width"] == 2
    bunny.build(accel="grid", grid_lambda=0.5, grid_max_resolution=8)
    st = bunny.stats()
    coarse = st["nodes"]
    assert max(st["resolution"]) <= 8 and "reference_cap" in st
    bunny.build(accel="grid", grid_lambda=8.0)
    assert bunny.stats()["nodes"] > coarse  # the grid's cells follow lambda
    bunny.build(accel="octree", octree_leaf_size=64, octree_max_depth=3)
    bunny.build(builder="sbvh", sbvh_budget=1.1)
    assert bunny.stats()["references"] <= 1.1 * bunny.stats()["triangles"]
    bunny.build(accel="kdtree", kd_max_depth=4, kd_max_references=2.0, kd_empty_bonus=0.0)
    assert bunny.stats()["max_depth"] <= 4
    with pytest.raises(ValueError, match="unknown build option 'wdth'"):
        bunny.build(wdth=4)
    with pytest.raises(ValueError, match="unknown ISA .sse9."):
        bunny.build(isa="sse9")
    with pytest.raises(ValueError, match="grid_max_resolution: expected an integer"):
        bunny.build(accel="grid", grid_max_resolution=2.5)
    with pytest.raises(ValueError, match="width"):
        bunny.build(width=3)
    bunny.build()


def test_every_accelerator_and_builder_agrees_with_brute_force(bunny):
    o, d = random_rays(bunny, 1000, seed=7)
    bunny.build(accel="brute")
    ref = bunny.intersect(o, d)
    ref_occ = bunny.occluded(o, d)
    assert (ref.prim >= 0).sum() > 200
    configs = [dict(accel=a) for a in bw.accel_names() if a != "brute"]
    configs += [dict(accel="bvh", builder=b, leaf_size=2) for b in bw.bvh_builder_names()]
    configs += [dict(accel="bvh", width=w, isa=i) for w in (2, 4, 8) for i in ("scalar", "auto")]
    for cfg in configs:
        bunny.build(**cfg)
        hits = bunny.intersect(o, d)
        np.testing.assert_array_equal(hits.prim, ref.prim, err_msg=str(cfg))
        np.testing.assert_array_equal(hits.t, ref.t, err_msg=str(cfg))
        np.testing.assert_array_equal(hits.u, ref.u, err_msg=str(cfg))
        np.testing.assert_array_equal(hits.v, ref.v, err_msg=str(cfg))
        np.testing.assert_array_equal(bunny.occluded(o, d), ref_occ, err_msg=str(cfg))
    bunny.build()


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_threads_give_identical_results(bunny, threads):
    o, d = random_rays(bunny, 20000, seed=11)
    ref = bunny.intersect(o, d, threads=0)
    hits = bunny.intersect(o, d, threads=threads)
    np.testing.assert_array_equal(hits.t, ref.t)
    np.testing.assert_array_equal(hits.prim, ref.prim)
    np.testing.assert_array_equal(bunny.occluded(o, d, threads=threads), ref.prim >= 0)


def test_queries_from_python_threads_in_parallel(bunny):
    """Several Python threads query one scene at once (the GIL is released while tracing)."""
    from concurrent.futures import ThreadPoolExecutor
    o, d = random_rays(bunny, 20000, seed=5)
    ref = bunny.intersect(o, d)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: bunny.intersect(o, d, threads=1), range(4)))
    for r in results:
        np.testing.assert_array_equal(r.prim, ref.prim)
        np.testing.assert_array_equal(r.t, ref.t)


# ----------------------------------------------------------------------------------------- errors

def test_shape_errors_are_value_errors():
    scene = bw.Scene(*quad())
    o, d = down_rays([[0.5, 0.5]] * 3)
    with pytest.raises(ValueError, match=r"origins: shape \(3, 2\) is not \(N, 3\)"):
        scene.intersect(o[:, :2], d)
    with pytest.raises(ValueError, match="directions: 2 rows but origins has 3"):
        scene.intersect(o, d[:2])
    with pytest.raises(ValueError, match="tmax"):
        scene.intersect(o, d, tmax=np.ones(2))
    with pytest.raises(ValueError, match="tmin"):
        scene.occluded(o, d, tmin=np.zeros((3, 1)))
    with pytest.raises(ValueError, match="vertices: shape"):
        bw.Scene(np.zeros(9), np.zeros((1, 3), np.int32))
    with pytest.raises(ValueError, match="faces: shape"):
        bw.Scene(np.zeros((3, 3)), np.zeros((1, 4), np.int32))


def test_dtype_and_type_errors_are_type_errors():
    scene = bw.Scene(*quad())
    o, d = down_rays([[0.5, 0.5]])
    with pytest.raises(TypeError, match="origins: dtype complex128"):
        scene.intersect(o.astype(np.complex128), d)
    with pytest.raises(TypeError, match="directions"):
        scene.intersect(o, np.array([["a", "b", "c"]]))
    with pytest.raises(TypeError, match="faces: dtype float32 is not an integer type"):
        bw.Scene(quad()[0], quad()[1].astype(np.float32))
    with pytest.raises(TypeError, match="tmax"):
        scene.intersect(o, d, tmax="far")
    with pytest.raises(TypeError, match="threads"):
        scene.intersect(o, d, threads="2")
    with pytest.raises(TypeError):
        scene.build(accel=3)
    with pytest.raises(TypeError):
        bw.Scene(quad()[0])
    with pytest.raises(TypeError, match="scene"):
        bw.render(42)
    with pytest.raises(TypeError, match="camera"):
        bw.render(scene, camera=(0, 0, 1))


def test_nan_and_bad_values_are_value_errors():
    v, f = quad()
    scene = bw.Scene(v, f)
    o, d = down_rays([[0.5, 0.5]] * 3)
    bad = o.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"origins\[2\] is not finite"):
        scene.intersect(bad, d)
    bad = d.copy()
    bad[1, 0] = np.inf
    with pytest.raises(ValueError, match=r"directions\[1\] is not finite"):
        scene.occluded(o, bad)
    with pytest.raises(ValueError, match=r"tmin\[0\] is NaN"):
        scene.intersect(o, d, tmin=math.nan)
    with pytest.raises(ValueError, match=r"tmax\[1\] is NaN"):
        scene.intersect(o, d, tmax=np.array([1.0, np.nan, 1.0]))
    vv = v.copy()
    vv[3, 2] = np.nan
    with pytest.raises(ValueError, match=r"vertices\[3\] is not finite"):
        bw.Scene(vv, f)
    with pytest.raises(ValueError, match="faces: index 5 is out of range for 4 vertices"):
        bw.Scene(v, f + 2)
    with pytest.raises(ValueError, match="faces: index -1 is negative"):
        bw.Scene(v, f.astype(np.int64) - 1)
    with pytest.raises(ValueError, match="thread count -1"):
        scene.intersect(o, d, threads=-1)


def test_unknown_names_pass_the_library_message():
    scene = bw.Scene(*quad())
    with pytest.raises(ValueError, match=r"unknown accelerator 'octopus' \(expected .*bvh"):
        scene.build(accel="octopus")
    with pytest.raises(ValueError, match="unknown BVH builder 'magic'"):
        scene.build(builder="magic")
    with pytest.raises(ValueError, match="leaf size 0"):
        scene.build(leaf_size=0)
    with pytest.raises(ValueError, match="traversal order"):
        scene.build(order="random")
    with pytest.raises(ValueError, match="sampler"):
        bw.render(scene, width=4, height=4, sampler="nope")
    with pytest.raises(ValueError, match="integrator"):
        bw.render(scene, width=4, height=4, integrator="nope")
    with pytest.raises(ValueError, match="width"):
        bw.render(scene, width=0, height=4)
    # A failed build keeps the previous accelerator usable.
    o, d = down_rays([[0.5, 0.2]])
    np.testing.assert_array_equal(scene.intersect(o, d).prim, [0])


def test_file_errors(tmp_path):
    with pytest.raises(OSError, match="nothing.obj"):
        bw.load(tmp_path / "nothing.obj")
    with pytest.raises(OSError):
        bw.load(tmp_path)  # a directory
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    with pytest.raises(ValueError, match="bad.obj"):
        bw.load(bad)
    weird = tmp_path / "mesh.xyz"
    weird.write_text("")
    with pytest.raises((ValueError, OSError), match="mesh.xyz"):
        bw.load(weird)
