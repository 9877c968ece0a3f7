"""The Python queries against `boxwood raycast` on the same rays file: bit-identical results."""
import subprocess

import numpy as np

from conftest import random_rays


def write_rays(path, o, d, tmin=0.0, tmax=np.inf):
    n = len(o)
    rays = np.empty((n, 8), dtype="<f4")
    rays[:, 0:3], rays[:, 3], rays[:, 4:7], rays[:, 7] = o, tmin, d, tmax
    rays.tofile(path)
    return rays


def test_closest_hits_match_the_cli(bunny, bunny_path, cli, tmp_path):
    o, d = random_rays(bunny, 5000, seed=21)
    tmax = np.where(np.arange(5000) % 7 == 0, 1.0, np.inf).astype(np.float32)  # some short rays
    write_rays(tmp_path / "r.rays", o, d, 0.0, tmax)
    subprocess.run([str(cli), "raycast", str(bunny_path), "--rays", str(tmp_path / "r.rays"),
                    "--out", str(tmp_path / "r.hits"), "--quiet"], check=True)
    rec = np.fromfile(tmp_path / "r.hits", dtype=np.dtype([("t", "<f4"), ("prim", "<u4"), ("u", "<f4"), ("v", "<f4")]))
    bunny.build()
    hits = bunny.intersect(o, d, 0.0, tmax)
    assert 500 < (hits.prim >= 0).sum() < 5000
    np.testing.assert_array_equal(hits.t, rec["t"])
    np.testing.assert_array_equal(hits.prim, np.where(rec["prim"] == 0xFFFFFFFF, -1, rec["prim"].astype(np.int64)))
    np.testing.assert_array_equal(hits.u, rec["u"])
    np.testing.assert_array_equal(hits.v, rec["v"])


def test_occlusion_matches_the_cli(bunny, bunny_path, cli, tmp_path):
    o, d = random_rays(bunny, 5000, seed=22)
    write_rays(tmp_path / "s.rays", o, d, 0.0, 0.9)
    subprocess.run([str(cli), "raycast", str(bunny_path), "--rays", str(tmp_path / "s.rays"),
                    "--out", str(tmp_path / "s.occ"), "--any-hit", "--quiet"], check=True)
    occ = np.fromfile(tmp_path / "s.occ", dtype=np.uint8)
    mask = bunny.occluded(o, d, tmax=0.9)
    assert 0 < mask.sum() < 5000
    np.testing.assert_array_equal(mask, occ == 1)
