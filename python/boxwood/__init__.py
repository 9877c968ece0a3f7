"""boxwood: a CPU ray tracer built around fast, exact acceleration structures.

    import numpy as np
    import boxwood as bw

    scene = bw.load("bunny.obj")            # or bw.Scene(vertices, faces), or bw.Scene(trimesh_mesh)
    scene.build(accel="bvh", builder="binned-sah")   # optional: queries build the default first
    hits = scene.intersect(origins, directions)      # (N, 3) arrays; hits.t, hits.prim, hits.u, hits.v
    mask = scene.occluded(origins, directions, tmax=10.0)
    image = bw.render(scene, width=320, height=240, spp=16, integrator="ao")   # (H, W, 3) float32

Arrays: coordinates may be any float or integer dtype and are converted once to C-contiguous
float32 (a C-contiguous float32 array is read in place, without a copy); faces may be any integer
dtype (int32, int64, uint32, ...) and are checked against the vertex count. Queries release the GIL
and run on all cores (``threads=N`` limits them).

Errors: ValueError for bad values and shapes, unknown names (the library's own message, which
lists the accepted names), NaN inputs and malformed files; TypeError for wrong types and dtypes;
OSError for files that cannot be read.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from . import _boxwood
from ._boxwood import accel_names, bvh_builder_names, integrator_names, sampler_names

__version__ = "0.1.0"
__all__ = [
    "Camera",
    "Hits",
    "Scene",
    "accel_names",
    "bvh_builder_names",
    "default_scene",
    "integrator_names",
    "load",
    "render",
    "sampler_names",
]

ArrayLike = Any
PathLike = Union[str, "os.PathLike[str]"]


def _numeric(a: ArrayLike, name: str, kinds: str) -> np.ndarray:
    """`a` as an ndarray whose dtype kind is in `kinds`, else TypeError naming `name`."""
    try:
        arr = np.asarray(a)
    except (TypeError, ValueError) as e:  # ragged lists and the like
        raise TypeError(f"{name}: cannot be read as a numeric array ({e})") from None
    if arr.dtype.kind not in kinds:
        want = "a float or integer" if "f" in kinds else "an integer"
        raise TypeError(f"{name}: dtype {arr.dtype} is not {want} type")
    return arr


def _points(a: ArrayLike, name: str) -> np.ndarray:
    """(N, 3) coordinates as C-contiguous float32; no copy when they already are."""
    arr = _numeric(a, name, "fiu")
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name}: shape {arr.shape} is not (N, 3)")
    return np.ascontiguousarray(arr, dtype=np.float32)


def _faces(a: ArrayLike, vertex_count: int) -> np.ndarray:
    arr = _numeric(a, "faces", "iu")
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"faces: shape {arr.shape} is not (F, 3)")
    if arr.size:
        lo, hi = int(arr.min()), int(arr.max())
        if lo < 0:
            raise ValueError(f"faces: index {lo} is negative")
        if hi >= vertex_count:
            raise ValueError(f"faces: index {hi} is out of range for {vertex_count} vertices")
    return np.ascontiguousarray(arr, dtype=np.uint32)


def _ray_bound(value: ArrayLike, name: str, n: int) -> np.ndarray:
    """tmin/tmax as a float32 array of length 1 (one value for all rays) or n."""
    if np.isscalar(value) or np.ndim(value) == 0:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
            raise TypeError(f"{name}: {value!r} is not a number")
        return np.array([value], dtype=np.float32)
    arr = _numeric(value, name, "fiu")
    if arr.ndim != 1 or arr.shape[0] != n:
        raise ValueError(f"{name}: shape {arr.shape} is neither a scalar nor ({n},)")
    return np.ascontiguousarray(arr, dtype=np.float32)


def _rays(origins: ArrayLike, directions: ArrayLike, tmin: ArrayLike, tmax: ArrayLike):
    o = _points(origins, "origins")
    d = _points(directions, "directions")
    if o.shape[0] != d.shape[0]:
        raise ValueError(f"directions: {d.shape[0]} rows but origins has {o.shape[0]}")
    n = o.shape[0]
    return o, d, _ray_bound(tmin, "tmin", n), _ray_bound(tmax, "tmax", n)


def _check_threads(threads: int) -> int:
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
        raise TypeError(f"threads: {threads!r} is not an integer")
    return int(threads)


class Hits:
    """Closest hits of a batch of N rays, as numpy arrays of length N.

    t: float32 ray parameter (+inf on a miss); prim: int32 primitive id (-1 on a miss);
    u, v: float32 barycentrics (the hit is (1-u-v)*p0 + u*p1 + v*p2); normal, point: (N, 3)
    float32 unit geometric normal (counter-clockwise front side) and hit position, present when
    requested (NaN on a miss), else None.
    """

    __slots__ = ("t", "prim", "u", "v", "normal", "point")

    def __init__(self, t, prim, u, v, normal=None, point=None):
        self.t: np.ndarray = t
        self.prim: np.ndarray = prim
        self.u: np.ndarray = u
        self.v: np.ndarray = v
        self.normal: Optional[np.ndarray] = normal
        self.point: Optional[np.ndarray] = point

    @property
    def hit(self) -> np.ndarray:
        """(N,) bool: True where the ray hit something."""
        return self.prim >= 0

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def __repr__(self) -> str:
        return f"Hits(n={len(self)}, hit={int(np.count_nonzero(self.hit))})"


class Scene:
    """Triangles (with materials and a camera when loaded from a file) and an accelerator.

    Scene(vertices, faces): a (V, 3) float array and an (F, 3) integer array; or Scene(mesh) for
    any object with `vertices` and `faces` arrays (a trimesh.Trimesh, for example). Triangle f is
    primitive id f. The accelerator is built on the first query unless build() was called.
    """

    def __init__(self, vertices: ArrayLike, faces: Optional[ArrayLike] = None):
        if faces is None:
            if hasattr(vertices, "vertices") and hasattr(vertices, "faces"):
                vertices, faces = vertices.vertices, vertices.faces
            else:
                raise TypeError("Scene(vertices, faces): give both arrays, or one object with "
                                "`vertices` and `faces` attributes")
        v = _points(vertices, "vertices")
        f = _faces(faces, v.shape[0])
        self._core = _boxwood.Scene.from_arrays(v, f)

    @classmethod
    def _wrap(cls, core: _boxwood.Scene) -> "Scene":
        self = cls.__new__(cls)
        self._core = core
        return self

    def build(self, accel: str = "bvh", builder: str = "binned-sah", leaf_size: int = 4, *, bins: int = 32,
              order: str = "distance", kernel: str = "iterative", triangle_test: str = "watertight",
              sah_traversal_cost: float = 1.0, sah_intersection_cost: float = 1.0, threads: int = 0,
              **tuning) -> "Scene":
        """Builds (or rebuilds) the accelerator and returns the scene.

        accel: one of accel_names(); builder: one of bvh_builder_names() (used by the BVH);
        leaf_size, bins, order (distance, split-axis-sign, centroid-axis), kernel (iterative,
        recursive), triangle_test (watertight, moller-trumbore) and the SAH costs mean what the
        CLI's options of the same names mean (docs/cli.md). threads: build threads, 0 = all cores.
        tuning: the CLI's per-structure options with underscores: width (--bvh-width: 0 auto,
        2, 4, 8), isa ("auto", "scalar", "avx2", "avx512"), kd_max_depth, kd_max_references,
        kd_empty_bonus, grid_lambda, grid_max_resolution, max_references, octree_leaf_size,
        octree_max_depth, sbvh_budget. Unknown names or out-of-range values raise ValueError with the
        library's message.
        """
        self._core.build(accel, builder, leaf_size, bins, order, kernel, triangle_test,
                         sah_traversal_cost, sah_intersection_cost, _check_threads(threads), tuning)
        return self

    def stats(self) -> dict:
        """The accelerator's statistics: the fields of `boxwood stats --json` (triangles, accel,
        builder, build_ms, sah_cost, nodes, leaves, max_depth, bytes) plus degenerate, leaf_size."""
        return self._core.stats()

    def intersect(self, origins: ArrayLike, directions: ArrayLike, tmin: ArrayLike = 0.0,
                  tmax: ArrayLike = math.inf, *, normal: bool = False, point: bool = False,
                  threads: int = 0) -> Hits:
        """Closest hit of each ray o + t*d with t in [tmin, tmax].

        origins, directions: (N, 3); tmin, tmax: scalars or (N,) arrays (tmax may be inf).
        Directions need not be unit length (t is in units of |d|). Non-finite origins or
        directions and NaN bounds raise ValueError. normal=True / point=True also fill
        Hits.normal / Hits.point. Runs without the GIL on all cores, or `threads`.
        """
        o, d, lo, hi = _rays(origins, directions, tmin, tmax)
        n = o.shape[0]
        t = np.empty(n, dtype=np.float32)
        prim = np.empty(n, dtype=np.int32)
        u = np.empty(n, dtype=np.float32)
        v = np.empty(n, dtype=np.float32)
        nrm = np.empty((n, 3), dtype=np.float32) if normal else None
        pts = np.empty((n, 3), dtype=np.float32) if point else None
        self._core.intersect(o, d, lo, hi, t, prim, u, v, nrm, pts, _check_threads(threads))
        return Hits(t, prim, u, v, nrm, pts)

    def occluded(self, origins: ArrayLike, directions: ArrayLike, tmin: ArrayLike = 0.0,
                 tmax: ArrayLike = math.inf, *, threads: int = 0) -> np.ndarray:
        """(N,) bool: True where anything lies on the ray within [tmin, tmax] (any hit)."""
        o, d, lo, hi = _rays(origins, directions, tmin, tmax)
        out = np.empty(o.shape[0], dtype=np.bool_)
        self._core.occluded(o, d, lo, hi, out.view(np.uint8), _check_threads(threads))
        return out

    @property
    def triangle_count(self) -> int:
        """Number of triangles; primitive ids run from 0 to triangle_count - 1."""
        return self._core.triangle_count

    def __len__(self) -> int:
        return self.triangle_count

    @property
    def bounds(self) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]:
        """((xmin, ymin, zmin), (xmax, ymax, zmax))."""
        return self._core.bounds

    @property
    def source(self) -> str:
        """The file the scene was loaded from ("arrays" for Scene(vertices, faces))."""
        return self._core.source

    @property
    def camera(self) -> Optional["Camera"]:
        """The camera stored in the scene file (glTF), or None."""
        c = self._core.camera
        return None if c is None else Camera(eye=c["eye"], target=c["target"], up=c["up"], fov=c["fov"])

    def triangles(self) -> np.ndarray:
        """(F, 3, 3) float32: the three vertices of every triangle, by primitive id."""
        out = np.empty((self.triangle_count, 3, 3), dtype=np.float32)
        self._core.triangle_array(out)
        return out

    def __repr__(self) -> str:
        return f"Scene({self.source!r}, triangles={self.triangle_count})"


def load(path: PathLike) -> Scene:
    """Loads a scene file: .obj (+.mtl), .ply, .gltf or .glb (by extension, case-insensitive).

    Primitive ids follow the file (meshes in order, faces in order, polygons fan-triangulated).
    Raises OSError when the file cannot be read and ValueError when it is malformed; the message
    names the file (and line).
    """
    return Scene._wrap(_boxwood.load(os.fspath(path)))


def default_scene() -> Scene:
    """The built-in procedural scene `boxwood render` draws with no SCENE (~146k triangles)."""
    return Scene._wrap(_boxwood.default_scene())


def _as_scene(scene: Any) -> Scene:
    if isinstance(scene, Scene):
        return scene
    if hasattr(scene, "vertices") and hasattr(scene, "faces"):
        return Scene(scene)
    raise TypeError(f"scene: {type(scene).__name__} is neither a boxwood.Scene nor an object with "
                    "`vertices` and `faces`")


def _vec3(value: Optional[Sequence[float]], name: str) -> Optional[Tuple[float, float, float]]:
    if value is None:
        return None
    arr = _numeric(value, f"camera.{name}", "fiu").astype(np.float64).reshape(-1)
    if arr.shape != (3,):
        raise ValueError(f"camera.{name}: expected 3 numbers, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"camera.{name}: {tuple(arr)} is not finite")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


@dataclass
class Camera:
    """A pinhole or thin-lens camera. Every field left None keeps the scene's default: the
    file's camera (glTF) or else a framing of the scene's bounds; for default_scene() its lens.

    eye, target, up: 3 numbers; fov: vertical field of view in degrees, in (0, 180);
    aperture: lens radius (0 = pinhole); focus_distance: > 0 (default |target - eye|);
    focus_surface: "plane" or "sphere".
    """

    eye: Optional[Sequence[float]] = None
    target: Optional[Sequence[float]] = None
    up: Optional[Sequence[float]] = None
    fov: Optional[float] = None
    aperture: Optional[float] = None
    focus_distance: Optional[float] = None
    focus_surface: str = "plane"


def render(scene: Any, width: int = 640, height: int = 480, spp: int = 16, sampler: str = "sobol", *,
           integrator: str = "path", max_depth: int = 8, seed: int = 0, rng: str = "counter",
           ao_distance: Optional[float] = None, env: Optional[Sequence[float]] = None,
           camera: Optional[Camera] = None, threads: int = 0) -> np.ndarray:
    """Renders `scene` and returns an (height, width, 3) float32 array, row 0 at the top.

    The values are the film's linear per-pixel means (what `boxwood render -o x.exr` writes):
    radiance for "path", the unoccluded fraction for "ao", normal components in [-1, 1] for
    "normals", distance for "depth", nodes visited + triangles tested for "heatmap" (all three
    channels; boxwood.plot.heatmap draws it). Options mean what `boxwood render`'s options of
    the same names mean (docs/cli.md, docs/rendering.md). The accelerator is the one the last
    scene.build() chose (default bvh). Deterministic: the same inputs give the same image at
    any thread count. The GIL is released while rendering.
    """
    s = _as_scene(scene)
    cam = camera if camera is not None else Camera()
    if not isinstance(cam, Camera):
        raise TypeError(f"camera: {type(cam).__name__} is not a boxwood.Camera")
    threads = _check_threads(threads)
    _boxwood.check_render_options(width, height, spp, threads)
    out = np.empty((height, width, 3), dtype=np.float32)
    env3 = None
    if env is not None:
        e = _numeric(env, "env", "fiu").astype(np.float64).reshape(-1)
        if e.size == 1:
            e = np.repeat(e, 3)
        if e.shape != (3,):
            raise ValueError(f"env: expected 1 or 3 numbers, got {e.size}")
        env3 = (float(e[0]), float(e[1]), float(e[2]))
    s._core.render(out, width, height, spp, sampler, rng, seed, integrator, max_depth, ao_distance, env3,
                   _vec3(cam.eye, "eye"), _vec3(cam.target, "target"), _vec3(cam.up, "up"), cam.fov,
                   cam.aperture, cam.focus_distance, cam.focus_surface, threads)
    return out
