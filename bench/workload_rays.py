#!/usr/bin/env python3
"""Writes `boxwood bench`'s three workloads for a scene as .rays files, so that one workload can be
timed or profiled alone (`boxwood bench SCENE --rays F [--any-hit]`, or under valgrind):

    PYTHONPATH=build/python .venv/bin/python bench/workload_rays.py SCENE OUT_PREFIX [--size 1024]

OUT_PREFIX_primary.rays: one ray per pixel centre of the scene's cameras.json camera (square
image, the camera's vertical field of view). OUT_PREFIX_diffuse.rays: a cosine-weighted bounce
about the geometric normal (turned to face the ray) from each primary hit, numpy's seed 1.
OUT_PREFIX_shadow.rays: from each primary hit towards the bench's point light (above the bounds'
centre, half a diagonal over the top), tmax the light's distance. tmin = 1e-4 x the bounds'
diagonal for both. These follow the bench's rules but not its random stream: on the bunny the
diffuse file visits 7.107 nodes per ray as the bench's own diffuse rays do.
"""
import argparse
import json
import math
from pathlib import Path

import numpy as np

import boxwood as bw


def write(path, o, d, tmin, tmax):
    a = np.empty((len(o), 8), dtype=np.float32)
    a[:, 0:3], a[:, 3], a[:, 4:7], a[:, 7] = o, tmin, d, tmax
    a.tofile(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("prefix")
    ap.add_argument("--size", type=int, default=1024, help="image width and height (default 1024)")
    args = ap.parse_args()
    scene = bw.load(args.scene)
    scene.build()
    lo, hi = (np.array(b, dtype=np.float64) for b in scene.bounds)
    cams = json.loads((Path(args.scene).parent / "cameras.json").read_text())
    cam = [v for v in cams.values() if isinstance(v, dict) and v.get("file") == Path(args.scene).name]
    if not cam:
        raise SystemExit(f"{args.scene}: no camera for it in cameras.json beside it")
    eye, target, up = (np.array(cam[0][k], dtype=np.float64) for k in ("eye", "target", "up"))
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    half = math.tan(math.radians(cam[0]["fov_deg"]) / 2)
    ys, xs = np.mgrid[0:args.size, 0:args.size]
    px = ((xs + 0.5) / args.size * 2 - 1).reshape(-1, 1) * half
    py = (1 - (ys + 0.5) / args.size * 2).reshape(-1, 1) * half
    d = f[None] + px * r[None] + py * u[None]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.broadcast_to(eye, d.shape)
    write(args.prefix + "_primary.rays", o, d, 0.0, np.inf)

    hits = scene.intersect(o, d, normal=True, point=True)
    p, n = hits.point[hits.hit].astype(np.float64), hits.normal[hits.hit].astype(np.float64)
    n[(n * d[hits.hit]).sum(1) > 0] *= -1
    rng = np.random.default_rng(1)
    u1, u2 = rng.random(len(p)), rng.random(len(p))
    t1 = np.cross(n, np.where(np.abs(n[:, :1]) > 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]]))
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(n, t1)
    radius, phi = np.sqrt(u1), 2 * math.pi * u2
    bounce = (t1 * (radius * np.cos(phi))[:, None] + t2 * (radius * np.sin(phi))[:, None] +
              n * np.sqrt(1 - u1)[:, None])
    tmin = 1e-4 * np.linalg.norm(hi - lo)
    write(args.prefix + "_diffuse.rays", p, bounce, tmin, np.inf)

    light = np.array([(lo[0] + hi[0]) / 2, hi[1] + 0.5 * np.linalg.norm(hi - lo), (lo[2] + hi[2]) / 2])
    to_light = light[None] - p
    dist = np.linalg.norm(to_light, axis=1)
    write(args.prefix + "_shadow.rays", p, to_light / dist[:, None], tmin, dist)
    print(f"{len(o)} primary rays, {len(p)} diffuse and shadow rays")


if __name__ == "__main__":
    main()
