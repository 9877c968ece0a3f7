#!/usr/bin/env python3
"""Plots and tables for docs/performance.md from `boxwood bench --json` reports.

    python3 bench/plot_bench.py DATA_DIR [--docs DOCS_DIR]

DATA_DIR holds one report per scene (scene-NAME.json) and per synthetic size
(synthetic-N.json, from `bench --synthetic N --build-only`). Writes into DOCS_DIR (default: the
repository's docs/):
  perf_mrays.png        Mrays/s per structure and builder, per scene and workload (all threads)
  perf_build_time.png   build ms against triangle count, log-log (synthetic scenes and real ones)
and replaces the generated section of performance.md (between the BEGIN/END GENERATED markers)
with one table per scene. matplotlib is installed with pip if it is missing.
"""
import argparse
import glob
import importlib
import json
import os
import subprocess
import sys

BEGIN = "<!-- BEGIN GENERATED (bench/plot_bench.py) -->"
END = "<!-- END GENERATED -->"
WORKLOADS = ["primary", "diffuse", "shadow", "file"]


def need_matplotlib():
    try:
        importlib.import_module("matplotlib")
    except ImportError:
        print("plot_bench: matplotlib missing, installing it with pip", file=sys.stderr)
        cmd = [sys.executable, "-m", "pip", "install", "--quiet", "matplotlib"]
        if subprocess.call(cmd) != 0:
            subprocess.check_call(cmd[:4] + ["--user", "--break-system-packages"] + cmd[4:])
        importlib.invalidate_caches()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def load(data_dir):
    scenes, synthetic = [], []
    for path in sorted(glob.glob(os.path.join(data_dir, "*.json"))):
        try:
            with open(path) as f:
                report = json.load(f)
        except (OSError, ValueError):
            print(f"plot_bench: skipping {path} (empty or incomplete: a run still going or failed)", file=sys.stderr)
            continue
        (synthetic if report["scene"].startswith("synthetic-") else scenes).append(report)
    scenes.sort(key=lambda r: r["triangles"])
    synthetic.sort(key=lambda r: r["triangles"])
    return scenes, synthetic


def short(scene):
    name = os.path.basename(scene)
    if name.startswith("scene."):  # viva_balloon/scene.gltf
        name = os.path.basename(os.path.dirname(scene))
    return os.path.splitext(name)[0]


def row_label(r):
    if r["system"] == "embree":
        return "embree " + r["kernel"]
    label = r["accel"] if r["accel"] == "brute" else r["builder"]
    if r["kernel"] != "single":
        label += " " + r["kernel"]
    elif r.get("order", "distance") != "distance":
        label += " " + r["order"]
    return label


def fmt(v, digits=2):
    if v is None:
        return "-"
    return f"{v:.3g}" if 0 < abs(v) < 0.1 else f"{v:.{digits}f}"


def table(report):
    names = [w for w in WORKLOADS if w in report.get("workloads", {})]
    head = ["system", "structure / kernel", "threads", "build ms", "SAH cost", "MB"] + \
           [f"{w} Mrays/s" for w in names] + [f"x{w[:4]}" for w in names] + \
           ["nodes/tris per ray (primary)", "check"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in report["results"]:
        m = r.get("mrays_per_s", {})
        ratio = r.get("ratio_to_embree", {})
        counts = r.get("counts", {}).get("primary")
        sampled = "sampled_rays" in r
        cells = [r["system"], row_label(r), str(r["threads"]), fmt(r["build_ms"], 1),
                 fmt(r.get("sah_cost")), fmt(r["bytes"] / 2**20) if "bytes" in r else "-"]
        cells += [fmt(m.get(w)) + ("*" if sampled and w in m else "") for w in names]
        cells += [fmt(ratio.get(w)) for w in names]
        cells.append(f"{counts['nodes_per_ray']:.1f} / {counts['triangles_per_ray']:.1f}" if counts else "-")
        agreement = r.get("agreement", {})
        check = r["status"] + (f" ({100 * min(agreement.values()):.2f}% agree)" if agreement else "")
        cells.append(check)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def markdown(scenes, synthetic):
    out = []
    if scenes:
        first = scenes[0]
        b, m = first["build"], first["machine"]
        out.append(f"Machine: {m['cpu']}, {m['logical_cores']} logical cores, {m['os']}. "
                   f"Compiler: {b['compiler']}; flags `{b['flags']}` ({b['build_type']}, ISA {b['isa']}); "
                   f"commit `{b['git_commit']}`. Embree {first['embree'].get('version', 'not built')}.")
        out.append("")
    for r in scenes:
        w = r.get("workloads", {})
        img = r.get("image", {})
        out.append(f"### {short(r['scene'])} ({r['triangles']:,} triangles)")
        out.append("")
        desc = ", ".join(f"{k} {v['rays']:,} rays" for k, v in w.items())
        out.append(f"{img.get('width', '?')}x{img.get('height', '?')}, {desc}; camera: "
                   f"{r.get('camera', {}).get('source', '-')}; median of {r['reps']} passes.")
        for note in r.get("notes", []):
            out.append(f"(*) {note}.")
        out.append("")
        out.append(table(r))
        out.append("")
    if synthetic:
        out.append("### Build time on synthetic scenes (random triangles in the unit cube)")
        out.append("")
        systems = []
        for r in synthetic:
            for row in r["results"]:
                key = (row_label(row), row["threads"])
                if key not in systems:
                    systems.append(key)
        head = ["triangles"] + [f"{s} x{t} (ms)" for s, t in systems]
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "---|" * len(head))
        for r in synthetic:
            byk = {(row_label(row), row["threads"]): row["build_ms"] for row in r["results"]}
            out.append("| " + " | ".join([f"{r['triangles']:,}"] + [fmt(byk.get(k), 1) for k in systems]) + " |")
        out.append("")
    return "\n".join(out)


def plot_mrays(plt, scenes, path):
    fig, axes = plt.subplots(3, 1, figsize=(11, 10), sharex=True)
    labels = []
    for r in scenes:
        tmax = max(row["threads"] for row in r["results"])
        for row in r["results"]:
            if row["threads"] == tmax and row["accel"] != "brute" and row_label(row) not in labels:
                if row["system"] == "embree" or (row["kernel"] == "single" and row.get("order") == "distance"):
                    labels.append(row_label(row))
    width = 0.8 / max(len(labels), 1)
    for ax, w in zip(axes, ["primary", "diffuse", "shadow"]):
        for k, label in enumerate(labels):
            xs, ys = [], []
            for i, r in enumerate(scenes):
                tmax = max(row["threads"] for row in r["results"])
                for row in r["results"]:
                    if row["threads"] == tmax and row_label(row) == label and w in row.get("mrays_per_s", {}):
                        xs.append(i + (k - len(labels) / 2 + 0.5) * width)
                        ys.append(row["mrays_per_s"][w])
            ax.bar(xs, ys, width, label=label)
        ax.set_ylabel(f"{w} Mrays/s")
        ax.set_yscale("log")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].legend(ncol=3, fontsize=8)
    axes[-1].set_xticks(range(len(scenes)))
    axes[-1].set_xticklabels([f"{short(r['scene'])}\n{r['triangles'] / 1000:.0f}k" for r in scenes], fontsize=8)
    tmax = max(row["threads"] for r in scenes for row in r["results"]) if scenes else 0
    fig.suptitle(f"Mrays/s per structure and builder ({tmax} threads; fast kernel, distance order)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_build(plt, scenes, synthetic, path):
    threads = sorted({row["threads"] for r in scenes + synthetic for row in r["results"]})
    fig, axes = plt.subplots(1, len(threads), figsize=(6 * len(threads), 5), squeeze=False)
    for ax, t in zip(axes[0], threads):
        series = {}
        for kind, reports in (("synthetic", synthetic), ("scene", scenes)):
            for r in reports:
                for row in r["results"]:
                    if row["threads"] != t or row["accel"] == "brute" or row["kernel"] == "packet16":
                        continue
                    if row["system"] == "boxwood" and (row["kernel"] != "single" or row.get("order") != "distance"):
                        continue
                    series.setdefault((row_label(row), kind), []).append((r["triangles"], row["build_ms"]))
        for k, ((label, kind), pts) in enumerate(sorted(series.items())):
            pts.sort()
            xs, ys = zip(*pts)
            if kind == "synthetic":
                ax.plot(xs, ys, "-o", markersize=3, label=f"{label} (synthetic)")
            else:
                ax.plot(xs, ys, "x", markersize=7, label=f"{label} (scenes)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("triangles")
        ax.set_ylabel("build ms")
        ax.set_title(f"build time, {t} thread(s)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data_dir")
    parser.add_argument("--docs", default=os.path.join(here, "..", "docs"))
    args = parser.parse_args()
    scenes, synthetic = load(args.data_dir)
    if not scenes and not synthetic:
        sys.exit(f"plot_bench: no reports in {args.data_dir}")
    plt = need_matplotlib()
    if scenes:
        plot_mrays(plt, scenes, os.path.join(args.docs, "perf_mrays.png"))
    plot_build(plt, scenes, synthetic, os.path.join(args.docs, "perf_build_time.png"))

    doc = os.path.join(args.docs, "performance.md")
    text = open(doc).read() if os.path.exists(doc) else f"# Performance\n\n{BEGIN}\n{END}\n"
    if BEGIN not in text or END not in text:
        text += f"\n{BEGIN}\n{END}\n"
    before, rest = text.split(BEGIN, 1)
    after = rest.split(END, 1)[1]
    with open(doc, "w") as f:
        f.write(before + BEGIN + "\n" + markdown(scenes, synthetic) + "\n" + END + after)
    print(f"plot_bench: wrote {doc}, perf_mrays.png, perf_build_time.png", file=sys.stderr)


if __name__ == "__main__":
    main()
