#!/usr/bin/env python3
"""Markdown table of `boxwood bench --accel all --vs embree --json` runs: one row per scene and
structure (1 thread), with Embree's single-ray row of the same run as the last row of each scene.

usage: bench/accel_table.py accel-SCENE.json...
"""
import json
import os
import sys

ORDER = ["bvh", "kdtree", "bih", "octree", "grid", "brute"]


def rate(row, workload):
    value = row.get("mrays_per_s", {}).get(workload)
    return "-" if value is None else f"{value:.2f}"


def main(paths):
    print("| scene | triangles | structure | build ms | SAH cost | bytes/tri | primary | diffuse | shadow |")
    print("|---|---|---|---|---|---|---|---|---|")
    for path in paths:
        with open(path) as f:
            run = json.load(f)
        scene = os.path.basename(run["scene"])
        tris = run["triangles"]
        rows = [r for r in run["results"] if r.get("threads") == 1]
        ours = {r["accel"]: r for r in rows if r["system"] == "boxwood" and r.get("kernel") == "single"}
        embree = [r for r in rows if r["system"] == "embree" and r.get("kernel") == "single"]
        for accel in ORDER:
            r = ours.get(accel)
            if r is None:
                continue
            note = " (sampled)" if accel == "brute" else ""
            print(f"| {scene} | {tris:,} | {accel}{note} | {r['build_ms']:.1f} | {r['sah_cost']:.1f} | "
                  f"{r['bytes'] / max(tris, 1):.0f} | {rate(r, 'primary')} | {rate(r, 'diffuse')} | {rate(r, 'shadow')} |")
        for r in embree:
            print(f"| {scene} | {tris:,} | Embree rtcIntersect1 | {r['build_ms']:.1f} | - | "
                  f"{r.get('bytes', 0) / max(tris, 1):.0f} | {rate(r, 'primary')} | {rate(r, 'diffuse')} | {rate(r, 'shadow')} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
