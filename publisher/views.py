"""Camera presets: the default three-quarter view and the six principal views, fitted to the model.

The same :class:`~publisher.model.View` values feed media9's views file, the native PDF's /3DView
dictionaries and the HTML viewer's named views, so every deliverable opens on the same picture.
"""

from __future__ import annotations

import numpy as np

from .framing import frame
from .model import Mesh, View
from .render import default_direction, up_vector

__all__ = ["standard_views", "fit_view"]


def fit_view(mesh: Mesh, view_id: str, title: str, direction: np.ndarray, up: np.ndarray,
             fov: float = 30.0, margin: float = 1.05) -> View:
    """A view from ``direction`` whose field of view holds the mesh's bounding sphere
    (:func:`.framing.frame`)."""
    framing = frame(mesh, direction, fov, margin)
    return View(view_id, title, tuple(float(c) for c in framing.centre),
                tuple(float(d) for d in framing.direction), float(framing.distance), tuple(float(u) for u in up),
                fov)


def standard_views(mesh: Mesh, up_axis: str = "z") -> tuple[View, ...]:
    """"default" (three-quarter front, slightly above), then front, back, left, right and top."""
    up = up_vector(up_axis)
    front = default_direction(up_axis)
    front = front - np.dot(front, up) * up
    front /= np.linalg.norm(front)
    # the principal front is the axis nearest the three-quarter direction's horizontal part
    axis = np.zeros(3)
    k = int(np.argmax(np.abs(front)))
    axis[k] = np.sign(front[k])
    right = np.cross(up, axis)  # the viewer's right when facing the front
    top_up = -axis  # looking down, the object's front faces the bottom of the picture
    views = [fit_view(mesh, "default", "Default view", default_direction(up_axis), up),
             fit_view(mesh, "front", "Front", axis, up), fit_view(mesh, "back", "Back", -axis, up),
             fit_view(mesh, "left", "Left", -right, up), fit_view(mesh, "right", "Right", right, up),
             fit_view(mesh, "top", "Top", up, top_up)]
    return tuple(views)
