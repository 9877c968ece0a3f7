"""matplotlib helpers: a heatmap of an image or per-pixel array, and a bar plot of a
`boxwood bench --json` report. matplotlib is imported only when a helper is called (it is the
optional extra `boxwood[plot]`; Debian's python3-matplotlib works too).

    import boxwood as bw, boxwood.plot
    cost = bw.render(scene, integrator="heatmap", spp=1)
    boxwood.plot.heatmap(cost, title="nodes + triangles per camera ray").figure.savefig("cost.png")
    boxwood.plot.bench("bench.json").figure.savefig("bench.png")
"""
from __future__ import annotations

import json
import os
from typing import Any, Optional, Sequence

import numpy as np

WORKLOADS = ("primary", "diffuse", "shadow", "file")


def _axes(ax):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt
    _, ax = plt.subplots()
    return ax


def heatmap(data: Any, ax: Any = None, *, cmap: str = "turbo", title: Optional[str] = None,
            colorbar: bool = True, log: bool = False, label: Optional[str] = None) -> Any:
    """Draws an (H, W) array, or channel 0 of an (H, W, 3) render (the `heatmap` and `depth`
    integrators store their value in every channel), row 0 at the top. Zeros (misses) are
    drawn as they are; log=True uses a logarithmic colour scale over the positive values.
    Returns the matplotlib Axes."""
    arr = np.asarray(data, dtype=np.float64)
    if arr.ndim == 3 and arr.shape[2] in (1, 3, 4):
        arr = arr[:, :, 0]
    if arr.ndim != 2:
        raise ValueError(f"heatmap: shape {np.shape(data)} is neither (H, W) nor (H, W, 3)")
    ax = _axes(ax)
    norm = None
    if log:
        from matplotlib.colors import LogNorm
        positive = arr[arr > 0]
        if positive.size:
            norm = LogNorm(vmin=positive.min(), vmax=positive.max())
    im = ax.imshow(arr, cmap=cmap, norm=norm, origin="upper", interpolation="nearest")
    ax.set_xticks([])
    ax.set_yticks([])
    if title is not None:
        ax.set_title(title)
    if colorbar:
        bar = ax.figure.colorbar(im, ax=ax)
        if label:
            bar.set_label(label)
    return ax


def _report(report: Any) -> dict:
    if isinstance(report, dict):
        data = report
    elif isinstance(report, (str, os.PathLike)) and os.path.isfile(report):
        with open(report) as f:
            data = json.load(f)
    elif isinstance(report, str):
        data = json.loads(report)
    else:
        raise TypeError(f"bench: {type(report).__name__} is not a dict, a JSON string or a file path")
    if not isinstance(data, dict) or not isinstance(data.get("results"), list):
        raise ValueError("bench: the report has no 'results' list (expected `boxwood bench --json` output)")
    return data


def _label(row: dict) -> str:
    if row.get("system") == "embree":
        name = "embree"
    elif row.get("accel") == "bvh":
        name = row.get("builder", "bvh")
    else:
        name = row.get("accel", "?")
    if row.get("kernel", "single") != "single":
        name += " " + row["kernel"]
    return f"{name} ({row.get('threads', '?')}T)"


def bench(report: Any, ax: Any = None, *, workloads: Optional[Sequence[str]] = None,
          title: Optional[str] = None) -> Any:
    """Grouped bars of Mrays/s from a `boxwood bench --json` report (a dict, a JSON string or a
    path): one group per workload (primary, diffuse, shadow, file), one bar per result row
    (system, builder or accelerator, kernel, threads). Returns the matplotlib Axes."""
    data = _report(report)
    rows = data["results"]
    present = [w for w in WORKLOADS if any(w in r.get("mrays_per_s", {}) for r in rows)]
    names = [w for w in (workloads or present) if w in present]
    ax = _axes(ax)
    width = 0.8 / max(len(rows), 1)
    for i, row in enumerate(rows):
        rates = row.get("mrays_per_s", {})
        xs = [k + (i - (len(rows) - 1) / 2) * width for k, w in enumerate(names) if w in rates]
        ys = [float(rates[w]) for w in names if w in rates]
        if ys:
            ax.bar(xs, ys, width, label=_label(row))
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names)
    ax.set_ylabel("Mrays/s")
    ax.set_title(title if title is not None else os.path.basename(str(data.get("scene", ""))))
    ax.legend(fontsize="small")
    return ax
