"""
boxwood's compiled core. Use the `boxwood` package, which wraps it with dtype conversion.
"""

from collections.abc import Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray


class Scene:
    """
    Triangles, materials and an optional camera, with an accelerator built on demand.
    """

    @staticmethod
    def from_arrays(vertices: Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu', writable=False)], faces: Annotated[NDArray[numpy.uint32], dict(shape=(None, 3), order='C', device='cpu', writable=False)]) -> Scene:
        """
        A one-mesh scene from (V, 3) float32 vertices and (F, 3) uint32 faces (C-contiguous). Raises ValueError for non-finite vertices or out-of-range indices.
        """

    def build(self, accel: str, builder: str, leaf_size: int, bins: int, order: str, kernel: str, triangle_test: str, sah_traversal_cost: float, sah_intersection_cost: float, threads: int, tuning: dict = {}) -> None:
        """
        Builds the accelerator (names checked by the library's BuildOptions::validate).
        """

    def stats(self) -> dict:
        """
        Statistics of the current accelerator (building the default first if needed).
        """

    def intersect(self, origins: Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu', writable=False)], directions: Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu', writable=False)], tmin: Annotated[NDArray[numpy.float32], dict(shape=(None,), order='C', device='cpu', writable=False)], tmax: Annotated[NDArray[numpy.float32], dict(shape=(None,), order='C', device='cpu', writable=False)], t: Annotated[NDArray[numpy.float32], dict(shape=(None,), order='C', device='cpu')], prim: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu')], u: Annotated[NDArray[numpy.float32], dict(shape=(None,), order='C', device='cpu')], v: Annotated[NDArray[numpy.float32], dict(shape=(None,), order='C', device='cpu')], normal: Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu')] | None, point: Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu')] | None, threads: int) -> None:
        """Closest hits written into the given arrays (GIL released, parallel)."""

    def occluded(self, origins: Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu', writable=False)], directions: Annotated[NDArray[numpy.float32], dict(shape=(None, 3), order='C', device='cpu', writable=False)], tmin: Annotated[NDArray[numpy.float32], dict(shape=(None,), order='C', device='cpu', writable=False)], tmax: Annotated[NDArray[numpy.float32], dict(shape=(None,), order='C', device='cpu', writable=False)], out: Annotated[NDArray[numpy.uint8], dict(shape=(None,), order='C', device='cpu')], threads: int) -> None:
        """
        Any-hit queries written into `out` as 0/1 bytes (GIL released, parallel).
        """

    def render(self, out: Annotated[NDArray[numpy.float32], dict(shape=(None, None, 3), order='C', device='cpu')], width: int, height: int, spp: int, sampler: str, rng: str, seed: int, integrator: str, max_depth: int, ao_distance: float | None, env: Sequence[float] | None, eye: Sequence[float] | None, target: Sequence[float] | None, up: Sequence[float] | None, fov: float | None, aperture: float | None, focus_distance: float | None, focus_surface: str, threads: int) -> dict:
        """Renders into `out` (height, width, 3) float32; returns statistics."""

    @property
    def triangle_count(self) -> int:
        """Number of triangles (primitive ids run from 0 to triangle_count - 1)."""

    @property
    def source(self) -> str:
        """File the scene came from."""

    @property
    def bounds(self) -> tuple:
        """Bounding box as ((xmin, ymin, zmin), (xmax, ymax, zmax))."""

    @property
    def camera(self) -> object:
        """The camera stored in the file (glTF), as a dict, or None."""

    def triangle_array(self, out: Annotated[NDArray[numpy.float32], dict(shape=(None, 3, 3), order='C')]) -> None:
        """Writes every triangle's three vertices, by primitive id, into `out`."""

def load(path: str) -> Scene:
    """
    Loads .obj (+.mtl), .ply, .gltf or .glb. OSError if unreadable, ValueError if malformed.
    """

def default_scene() -> Scene:
    """The built-in render scene (the one `boxwood render` draws by default)."""

def accel_names() -> list[str]:
    """Accelerator names the library accepts."""

def bvh_builder_names() -> list[str]:
    """BVH builder names the library accepts."""

def sampler_names() -> list[str]:
    """Sampler names the renderer accepts."""

def check_render_options(width: int, height: int, spp: int, threads: int) -> None:
    """
    Raises ValueError when the image size, spp or thread count is out of range.
    """

def integrator_names() -> list[str]:
    """Integrator names the renderer accepts."""
