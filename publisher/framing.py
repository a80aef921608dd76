"""Framing a mesh: the bounding sphere every camera fits (the renderer's cameras for the poster and
thumbnails, the views every deliverable opens on, the centre and radius the HTML viewer is given),
decided once so they frame alike."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import Mesh

__all__ = ["Framing", "bounding_sphere", "frame"]


@dataclass(frozen=True)
class Framing:
    """A camera that holds a sphere: it looks at ``centre`` (3,) float64 from ``centre + distance *
    direction``, ``direction`` (3,) float64 a unit vector towards the camera."""

    centre: np.ndarray
    direction: np.ndarray
    distance: float


def bounding_sphere(mesh: Mesh) -> tuple[np.ndarray, float]:
    """(centre (3,) float64, radius): the sphere around the mesh's bounding box (centre of the box, half
    its diagonal; at least 1e-9 so a single point still has a size)."""
    lo, hi = mesh.bounds()
    return (lo + hi) / 2, max(float(np.linalg.norm(hi - lo)) / 2, 1e-9)


def frame(mesh: Mesh, direction, fov: float, margin: float) -> Framing:
    """The framing from ``direction`` ((3,), any length) at which the mesh's bounding sphere, grown by
    ``margin``, just fills a vertical field of view of ``fov`` degrees."""
    centre, radius = bounding_sphere(mesh)
    direction = np.asarray(direction, float) / np.linalg.norm(direction)
    return Framing(centre, direction, margin * radius / np.sin(np.radians(fov) / 2))
