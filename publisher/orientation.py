"""Which way is up: the up axis estimated from the scan's own geometry and its file's hints.

Scans of heritage objects carry no reliable up direction (PLY, OBJ and the point-cloud formats have no
convention; glTF's +Y is often ignored by exporters), so :func:`estimate_up_axis` looks at the shape
itself. Each cue gives every signed axis (x, y, z, -x, -y, -z) a score, in shares of the surface:

- **base**: the cross-section at the bottom extreme is wide and the one at the top is narrow (a plinth, a
  bust's shoulders, the feet of a figurine against a head or a crown);
- **flat base**: a flat region at the bottom extreme facing down (a cut or a plinth);
- **open side**: scans are open underneath: a hole in a mesh (where its faces' area vectors do not cancel)
  or an extreme slab whose points form a ring with no cap;
- **normals**: scanners see surfaces from above: more surface faces up (ground, roofs, shoulders) than
  down (the undersides);
- **hints**: the format's convention (glTF's +Y mandated by the specification, survey formats' Z),
  georeferenced coordinates (Z), and an explicit up axis in the file's header comments.

The scores are added with fixed weights; the confidence grows with the margin between the best axis and
the runner-up. Below :data:`CONFIDENT` the format's convention is kept and a one-line
:class:`~publisher.errors.PublisherWarning` says what was seen. Everything works on a fixed-size sample
of the surface (area-weighted points on faces, or a subset of a cloud's points), so a mesh of a million
faces takes a fraction of a second.
"""

from __future__ import annotations

import itertools
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

from .errors import PublisherWarning
from .model import Mesh

if TYPE_CHECKING:
    from .config import Project
    from .model import Scan

__all__ = ["AXES", "CONFIDENT", "UpEstimate", "axis_rotations", "estimate_up_axis", "format_convention",
           "read_header_hints", "resolve_up_axis"]

AXES = ("x", "y", "z", "-x", "-y", "-z")
"""The signed axes, in the order of every (6,) score array."""
_DIRECTIONS = np.concatenate([np.eye(3), -np.eye(3)])

CONFIDENT = 0.5
"""Confidence below which the format's convention is kept (and a warning says so)."""

SAMPLE = 60_000
"""Points the cues look at (area-weighted on a mesh's faces, or a subset of a cloud)."""
_FACES = 4 * SAMPLE
"""Faces of a larger mesh drawn (uniformly) to stand for it."""
_SLAB = 0.03
"""Thickness of the extreme slabs, as a share of the extent along the axis."""
_GRID = 24
"""Cells per side of the grid a slab's cross-section is measured on."""
_MESH_WEIGHTS = {"base": 1.0, "flat base": 1.0, "open side": 1.0, "hole": 2.0, "normals": 1.0}
"""Weights of the cues on a mesh: an object's shape (base, cut, holes) says most."""
_CLOUD_WEIGHTS = {"base": 0.5, "flat base": 1.0, "open side": 1.0, "hole": 0.0, "normals": 2.0}
"""Weights on a point cloud: scanners see the ground and roofs from above and never the undersides, so
the normals say most; terrain and vegetation at a site's edges blur the base."""
_MARGIN_SCALE = 0.03
"""The margin (in weighted score) at which the confidence is one half."""


@dataclass(frozen=True)
class UpEstimate:
    """The up axis of a scan and how sure the estimate is.

    axis : one of :data:`AXES`, the axis to use (the format's convention when ``fallback``)
    confidence : 0..1, from the margin between the best and the second-best axis
    cues : what was seen, one short phrase each, strongest first
    fallback : True when the estimate was not sure enough and the format's convention was kept
    estimated : the geometry's best axis (equal to ``axis`` unless ``fallback``)
    scores : (6,) weighted score per axis of :data:`AXES`
    """

    axis: str
    confidence: float
    cues: tuple[str, ...]
    fallback: bool
    estimated: str
    scores: tuple[float, ...]

    def summary(self) -> str:
        """One line: the axis, how sure, and the cues."""
        how = (f"kept the format's {self.axis} (the geometry suggests {self.estimated}, "
               f"confidence {self.confidence:.2f})" if self.fallback
               else f"{self.axis} (confidence {self.confidence:.2f})")
        return f"up axis {how}: {'; '.join(self.cues) or 'no cue'}"


def axis_rotations() -> list[np.ndarray]:
    """The 24 proper rotations that map axes onto axes (the ways a scan can be turned by quarter turns),
    each (3, 3) float64, the identity first."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            r = np.zeros((3, 3))
            r[np.arange(3), perm] = signs
            if np.linalg.det(r) > 0:
                out.append(r)
    return out


def format_convention(format_hint: str | None) -> str:
    """The up axis a format implies: glTF mandates +Y and OBJ exporters mostly follow it; survey and
    point-cloud formats are Z up."""
    return "y" if format_hint in ("gltf", "obj") else "z"


# ---------------------------------------------------------------------------------------------- sampling

def surface_sample(mesh: Mesh, n: int = SAMPLE, seed: int = 0
                   ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """Points on the surface, their outward unit normals, and the hole vector.

    Returns (points (k, 3) float64, normals (k, 3) float64 or None, hole (3,) float64). A mesh: ``n``
    area-weighted points on its faces with the face normals, flipped when the mesh winds inwards
    (negative signed volume). A cloud: at most ``n`` of its points and their normals, and no hole.
    A mesh of more than :data:`_FACES` faces is represented by that many of them drawn uniformly.
    The draws depend on the seed and the face areas only, so a rotated mesh gives the rotated sample.

    The hole vector is the area vector that would close the mesh's holes, outward, over its total area:
    the area vectors of a closed surface cancel and what is left over is minus the caps of its holes,
    so it points out through the holes (down, for a scan open underneath); zero when closed.
    """
    rng = np.random.default_rng(seed)
    v = np.asarray(mesh.vertices, np.float64)
    if mesh.is_point_cloud:
        pick = np.sort(rng.integers(0, len(v), n)) if len(v) > n else slice(None)
        normals = None if mesh.normals is None else np.asarray(mesh.normals[pick], np.float64)
        return v[pick], normals, np.zeros(3)
    faces = mesh.faces
    if len(faces) > _FACES:                                     # a uniform subset stands for the whole
        faces = faces[np.sort(rng.integers(0, len(faces), _FACES))]   # sorted: gathers stay local
    corners = v[faces]                                          # (m, 3, 3)
    a, b = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    cross = np.cross(a, b)
    area = np.sqrt(np.einsum("ij,ij->i", cross, cross))
    total = area.sum()
    if not total > 0:
        return v, None, np.zeros(3)
    summed = cross.sum(0)
    volume = np.einsum("ij,ij->", corners[:, 0], cross) - v.mean(0) @ summed    # about the centroid
    outward = 1.0 if volume >= 0 else -1.0
    face = np.minimum(np.searchsorted(np.cumsum(area), rng.random(n) * total), len(area) - 1)
    r = rng.random((n, 2))
    r[r.sum(1) > 1] = 1 - r[r.sum(1) > 1]
    points = corners[face, 0] + a[face] * r[:, :1] + b[face] * r[:, 1:]
    normals = cross[face] * (outward / np.maximum(area[face], 1e-300))[:, None]
    return points, normals, -summed * outward / total


# ---------------------------------------------------------------------------------------------- cues

@dataclass(frozen=True)
class _Slab:
    """The cross-section of one extreme slab on a grid: ``footprint`` (share of the object's
    cross-section its filled outline covers) and ``cover`` (share of that outline holding points)."""

    footprint: float
    cover: float


def _slab(points2: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> _Slab:
    """points2 : (k, 2) the slab's points in the two other axes; lo, hi : (2,) the object's bounds."""
    if len(points2) < 3:
        return _Slab(0.0, 1.0)
    cell = np.clip(((points2 - lo) / np.maximum(hi - lo, 1e-300) * _GRID).astype(np.int64), 0, _GRID - 1)
    counts = np.bincount(cell[:, 0] * _GRID + cell[:, 1], minlength=_GRID * _GRID).reshape(_GRID, _GRID)
    occupied = counts >= 2                      # a lone stray point does not make a cell
    outline = ndimage.binary_fill_holes(occupied | ndimage.binary_closing(occupied))
    filled = int(outline.sum())
    return _Slab(filled / _GRID**2, float(occupied.sum()) / filled if filled else 1.0)


def geometry_cues(points: np.ndarray, normals: np.ndarray | None, hole: np.ndarray) -> dict[str, np.ndarray]:
    """The geometric cues' (6,) scores per signed axis of :data:`AXES` (each antisymmetric: the score
    of -d is minus that of d).

    points, normals, hole : from :func:`surface_sample`.
    """
    lo, hi = np.percentile(points, 0.5, axis=0), np.percentile(points, 99.5, axis=0)
    extent = np.maximum(hi - lo, 1e-300)
    base, flat, open_ = np.zeros(6), np.zeros(6), np.zeros(6)
    for k in range(3):                          # three axes, each slab measured once
        other = [j for j in range(3) if j != k]
        h = (points[:, k] - lo[k]) / extent[k]
        low, high = h < _SLAB, h > 1 - _SLAB
        bottom = _slab(points[low][:, other], lo[other], hi[other])
        top = _slab(points[high][:, other], lo[other], hi[other])
        base[k] = bottom.footprint - top.footprint
        open_[k] = bottom.footprint * (1 - bottom.cover) - top.footprint * (1 - top.cover)
        if normals is not None:
            flat[k] = (np.count_nonzero(low & (normals[:, k] < -0.9))
                       - np.count_nonzero(high & (normals[:, k] > 0.9))) / len(points)
    cues = {"base": base, "flat base": flat, "open side": open_, "hole": np.concatenate([-hole, hole])}
    for name in ("base", "flat base", "open side"):
        cues[name][3:] = -cues[name][:3]
    if normals is not None:
        up = np.count_nonzero(normals > 0.9, axis=0) / len(points)
        down = np.count_nonzero(normals < -0.9, axis=0) / len(points)
        cues["normals"] = np.concatenate([up - down, down - up])
    return cues


_HINT = re.compile(r"\bup(?:[\s_-]*axis)?[\s:=]*([+-]?[xyz])\b|(?<![\w+-])([+-]?[xyz])[\s_-]*up\b", re.IGNORECASE)
"""An up axis said in words: "up_axis z", "up axis: -x", "UP=Y", "Z-up", "Y_UP", "-z up"."""


def read_header_hints(path: str | Path) -> tuple[str, ...]:
    """The comment lines of a PLY header or the leading comments of an OBJ file (at most 64 kB read),
    where an exporter may have said which axis is up ("comment up_axis z", "# Y_UP")."""
    path = Path(path)
    try:
        with open(path, "rb") as handle:
            head = handle.read(65536).decode("latin-1")
    except OSError:
        return ()
    lines = head.splitlines()
    if path.suffix.lower() == ".ply":
        end = next((i for i, line in enumerate(lines) if line.strip() == "end_header"), len(lines))
        return tuple(line.split(None, 1)[1] for line in lines[:end]
                     if line.startswith(("comment ", "obj_info ")) and len(line.split(None, 1)) > 1)
    if path.suffix.lower() == ".obj":
        return tuple(line[1:].strip() for line in lines[:200] if line.startswith("#"))
    return ()


def hint_cues(format_hint: str | None, header_hints: Sequence[str], georeferenced: bool
              ) -> tuple[np.ndarray, list[str]]:
    """(6,) scores from what the file says, and the phrases naming them."""
    score, said = np.zeros(6), []

    def vote(axis: str, weight: float, why: str) -> None:
        i = AXES.index(axis)
        score[i] += weight
        score[(i + 3) % 6] -= weight
        said.append(why)

    for line in header_hints:
        match = _HINT.search(line)
        if match:
            axis = (match.group(1) or match.group(2)).lower().lstrip("+")
            vote(axis, 0.3, f"the header says {line.strip()!r}")
            break
    if georeferenced:
        vote("z", 0.1, "georeferenced coordinates (Z up)")
    elif format_hint in ("las", "e57"):
        vote("z", 0.05, f"{format_hint.upper()} convention (Z up)")
    elif format_hint == "gltf":
        vote("y", 0.02, "glTF convention (+Y up)")
    return score, said


# ---------------------------------------------------------------------------------------------- estimate

_PHRASES = {"base": "wider at {bottom} than at {top}", "flat base": "flat base facing {bottom}",
            "open side": "open at {bottom} (a ring with no cap)", "hole": "holes facing {bottom}",
            "normals": "more surface facing {top} than {bottom}"}


def _opposite(axis: str) -> str:
    return axis[1:] if axis.startswith("-") else f"-{axis}"


def estimate_up_axis(mesh: Mesh, format_hint: str | None = None, header_hints: Sequence[str] = (), *,
                     georeferenced: bool = False) -> UpEstimate:
    """The up axis of ``mesh`` from its geometry and its file's hints (see the module docstring).

    format_hint : the reader's format name ("ply", "obj", "gltf", "las", "e57", "xyz"), whose convention
        is the fallback; header_hints : comment lines of the file's header (:func:`read_header_hints`);
    georeferenced : the coordinates are georeferenced (Z up).
    """
    points, normals, hole = surface_sample(mesh)
    cues = geometry_cues(points, normals, hole)
    hints, said = hint_cues(format_hint, header_hints, georeferenced)
    weights = _CLOUD_WEIGHTS if mesh.is_point_cloud else _MESH_WEIGHTS
    weighted = {name: weights[name] * value for name, value in cues.items()}
    scores = sum(weighted.values()) + hints
    order = np.argsort(-scores, kind="stable")
    best, runner = int(order[0]), int(order[1])
    margin = float(scores[best] - scores[runner])
    confidence = margin / (margin + _MARGIN_SCALE) if margin > 0 else 0.0
    axis = AXES[best]
    supporting = sorted(((value[best], name) for name, value in weighted.items() if value[best] > 0.005),
                        reverse=True)
    seen = [_PHRASES[name].format(bottom=_opposite(axis), top=axis) for _, name in supporting] + said
    fallback = confidence < CONFIDENT
    return UpEstimate(axis=format_convention(format_hint) if fallback else axis, confidence=round(confidence, 3),
                      cues=tuple(seen), fallback=fallback, estimated=axis,
                      scores=tuple(round(float(s), 4) for s in scores))


def resolve_up_axis(project: Project, mesh: Mesh, scan: Scan) -> Project:
    """``project`` with ``up_axis = "auto"`` replaced by the axis estimated from ``mesh`` (the full
    surface) and ``scan`` (its format, header and origin); any other value is returned unchanged.
    Warns (one line, what was seen) when the estimate is unsure and the format's convention is kept."""
    if project.up_axis != "auto":
        return project
    # a cloud is judged as read (as `publisher init` sees it), not by its reconstruction's trimmed edges
    hints = read_header_hints(scan.sources[0]) if scan.sources else ()
    estimate = estimate_up_axis(scan.mesh if scan.mesh.is_point_cloud else mesh, scan.format, hints,
                                georeferenced=bool(np.any(scan.origin)))
    if estimate.fallback:
        warnings.warn(f"{scan.sources[0] if scan.sources else 'scan'}: up_axis = \"auto\": {estimate.summary()}; "
                      "set up_axis in the project file", PublisherWarning, stacklevel=2)
    return project.model_copy(update={"up_axis": estimate.axis})
