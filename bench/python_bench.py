#!/usr/bin/env python3
"""Closest-hit throughput from Python: boxwood against embreex and Open3D's RaycastingScene, and
the `boxwood raycast` CLI, all on the same primary rays (a pinhole camera's rays through a
W x H image of a scene, 1000 x 1000 = 1M by default), at 1 and 2 threads.

    .venv/bin/pip install embreex open3d       # the `bench` extra (pip install '.[bench]')
    PYTHONPATH=build/python .venv/bin/python bench/python_bench.py [SCENE] [--repeat 7]

The camera comes from the scenes folder's cameras.json when it names the scene, else a framing
of its bounds. Every figure is the median over --repeat rounds of the query alone (no build, no
ray generation), in Mrays/s, with the best round beside it (the one least disturbed by other
load); the CLI's figure is the trace time it logs. The rounds run every system once in turn, so
a shared machine's load falls on all of them alike. The systems' hits are
compared (the share of rays with the same primitive id) as a sanity check. Prints a table and,
with --json, one JSON object. A system that is not installed is reported as missing.
"""
import argparse
import json
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT_SCENE = ROOT.parent / "shared" / "scenes" / "stanford_bunny.obj"


def camera_for(scene_path, bounds):
    cams = pathlib.Path(scene_path).parent / "cameras.json"
    if cams.is_file():
        for entry in json.loads(cams.read_text()).values():
            if isinstance(entry, dict) and entry.get("file") == pathlib.Path(scene_path).name:
                return (np.array(entry["eye"]), np.array(entry["target"]), np.array(entry.get("up", [0, 1, 0])),
                        float(entry.get("fov_deg", 40.0)))
    lo, hi = (np.array(b, dtype=np.float64) for b in bounds)
    center, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    return center + np.array([0, 0.35, 1.0]) / np.linalg.norm([0, 0.35, 1.0]) * radius / np.sin(np.radians(20)) * 1.05, \
        center, np.array([0.0, 1.0, 0.0]), 40.0


def primary_rays(eye, target, up, fov, width, height):
    """Pinhole rays through pixel centres, row 0 at the top (the renderer's convention)."""
    f = target - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    hh = np.tan(np.radians(fov) / 2)
    hw = hh * width / height
    xs = (2 * (np.arange(width) + 0.5) / width - 1) * hw
    ys = (1 - 2 * (np.arange(height) + 0.5) / height) * hh
    sx, sy = np.meshgrid(xs, ys)
    d = f + sx[..., None] * r + sy[..., None] * u
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    d = d.reshape(-1, 3).astype(np.float32)
    o = np.broadcast_to(eye.astype(np.float32), d.shape).copy()
    return o, d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", nargs="?", default=str(DEFAULT_SCENE))
    ap.add_argument("--width", type=int, default=1000)
    ap.add_argument("--height", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    ap.add_argument("--cli", default=str(ROOT / "build" / "bin" / "boxwood"))
    ap.add_argument("--cpu", action="store_true",
                    help="time by process CPU time instead of wall time; only the in-process systems at "
                         "1 thread (a steadier comparison on a loaded machine)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    threads = [1] if args.cpu else [int(t) for t in args.threads.split(",")]
    clock = time.process_time if args.cpu else time.perf_counter

    import boxwood as bw
    scene = bw.load(args.scene)
    scene.build()
    tris = scene.triangles()
    vertices = tris.reshape(-1, 3)
    faces = np.arange(len(vertices), dtype=np.int32).reshape(-1, 3)  # primitive id = face index
    o, d = primary_rays(*camera_for(args.scene, scene.bounds), args.width, args.height)
    n = len(o)
    rows, prims = [], {}

    def add(system, t, rate, note="", best=None):
        rows.append({"system": system, "threads": t, "mrays_per_s": rate, "best_mrays_per_s": best, "note": note})

    ref = scene.intersect(o, d)
    prims["boxwood"] = ref.prim
    cases = []  # (system, threads, run() -> Mrays/s, note)

    def timed(fn):
        def run():
            start = clock()
            fn()
            return n / (clock() - start) / 1e6
        return run

    for t in threads:
        cases.append(("boxwood (python)", t, timed(lambda t=t: scene.intersect(o, d, threads=t)), ""))

    tmp = tempfile.TemporaryDirectory()
    if args.cpu:
        pass  # the CLI runs in another process: its CPU time is not comparable
    elif os.path.isfile(args.cli):
        rays_path, hits_path = os.path.join(tmp.name, "p.rays"), os.path.join(tmp.name, "p.hits")
        rays = np.empty((n, 8), dtype="<f4")
        rays[:, 0:3], rays[:, 3], rays[:, 4:7], rays[:, 7] = o, 0.0, d, np.inf
        rays.tofile(rays_path)

        def cli_run(t):
            log = subprocess.run([args.cli, "raycast", args.scene, "--rays", rays_path, "--out", hits_path,
                                  "--threads", str(t)], check=True, capture_output=True, text=True).stderr
            return float(re.search(r"traced \d+ rays in [\d.]+ ms \(([\d.]+) Mrays/s\)", log).group(1))
        for t in threads:
            cases.append(("boxwood raycast (CLI)", t, lambda t=t: cli_run(t), "trace time it logs"))
        cli_run(threads[0])
        hits = np.fromfile(hits_path, dtype=np.dtype([("t", "<f4"), ("prim", "<u4"), ("u", "<f4"), ("v", "<f4")]))
        prims["cli"] = np.where(hits["prim"] == 0xFFFFFFFF, -1, hits["prim"].astype(np.int64))
    else:
        add("boxwood raycast (CLI)", 0, None, f"missing: {args.cli}")

    try:
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh
        es = rtcore_scene.EmbreeScene()
        TriangleMesh(es, vertices.astype(np.float32), faces)
        prims["embreex"] = np.asarray(es.run(o, d, output=1)["primID"]).astype(np.int64)
        # embreex has no thread setting: its run() is one loop over the rays on the calling thread.
        cases.append(("embreex", 1, timed(lambda: es.run(o, d, output=1)), "no thread setting (one loop)"))
    except ImportError as e:
        add("embreex", 0, None, f"missing: {e}")

    try:
        import open3d as o3d
        rs = o3d.t.geometry.RaycastingScene()
        rs.add_triangles(o3d.core.Tensor(vertices.astype(np.float32)), o3d.core.Tensor(faces.astype(np.uint32)))
        rays6 = o3d.core.Tensor(np.hstack([o, d]))
        prim = rs.cast_rays(rays6)["primitive_ids"].numpy().astype(np.int64)
        prims["open3d"] = np.where(prim == 0xFFFFFFFF, -1, prim)
        for t in threads:
            cases.append(("open3d RaycastingScene", t, timed(lambda t=t: rs.cast_rays(rays6, nthreads=t)), ""))
    except (ImportError, OSError) as e:
        add("open3d RaycastingScene", 0, None, f"missing: {e} (Open3D needs Debian's libusb-1.0-0)")

    # Round robin: every repeat runs each case once, so the machine's load affects all alike.
    for _, _, run, _ in cases:
        run()  # warm-up (first touch, thread pools)
    rates = [[] for _ in cases]
    for _ in range(args.repeat):
        for i, (_, _, run, _) in enumerate(cases):
            rates[i].append(run())
    for (system, t, _, note), r in zip(cases, rates):
        add(system, t, statistics.median(r), note, max(r))
    tmp.cleanup()
    order = {"boxwood (python)": 0, "boxwood raycast (CLI)": 1, "embreex": 2, "open3d RaycastingScene": 3}
    rows.sort(key=lambda r: (r["threads"], order.get(r["system"], 9)))

    agree = {k: float(np.mean(v == prims["boxwood"])) for k, v in prims.items() if k != "boxwood"}
    result = {"scene": args.scene, "rays": n, "clock": "cpu" if args.cpu else "wall", "hit": int((ref.prim >= 0).sum()), "repeat": args.repeat,
              "results": rows, "same_prim_as_boxwood": agree}
    if args.json:
        print(json.dumps(result, indent=1))
        return
    print(f"{args.scene}: {n} primary rays ({args.width}x{args.height}), {result['hit']} hit; "
          f"{'CPU' if args.cpu else 'wall'} time, {args.repeat} rounds")
    print(f"{'system':26s} {'threads':>7s} {'median':>9s} {'best':>9s}  (Mrays/s)")
    for r in rows:
        rate = "-" if r["mrays_per_s"] is None else f"{r['mrays_per_s']:9.2f}"
        best = "-" if r["best_mrays_per_s"] is None else f"{r['best_mrays_per_s']:9.2f}"
        print(f"{r['system']:26s} {r['threads']:7d} {rate:>9s} {best:>9s}  {r['note']}")
    print("same primitive id as boxwood: " + ", ".join(f"{k} {v:.4%}" for k, v in agree.items()))


if __name__ == "__main__":
    sys.exit(main())
