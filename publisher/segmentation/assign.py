"""Give every face exactly one segment, from the project's ``[[segments]]``.

Three ways, one per project (mixing per-file segments with the others is refused by the schema):
- one input file per segment: ingest fuses them with the segment's code as the face label (clouds
  carry it per point; the reconstructed faces take the label of their nearest point);
- rules, evaluated in file order, the first rule that takes a face wins; halfspace and band planes
  first cut the crossing faces exactly, so the border lies on the plane;
- values of a label attribute (per-face labels of the input, or a per-vertex scalar field) mapped to
  segments through their ``labels`` tables.
A segment with none of these takes every face no other segment takes. Problems that leave the build
right (a rule that selects nothing, rules that overlap) are warnings; faces or labels that belong to no
segment are errors naming the rule or label.
"""

from __future__ import annotations

import colorsys
import warnings
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from ..config import BandRule, BoxRule, CylinderRule, HalfSpaceRule, PlaneRule, Project, SegmentSpec, SphereRule
from ..errors import ConfigError, PublisherWarning
from ..model import Link, Mesh, Segment
from .cut import cut_by_plane

__all__ = ["segment_model", "segments_from_specs", "rule_mask", "rule_planes", "palette",
           "labels_from_points", "POINT_LABEL"]

POINT_LABEL = "__segment__"
"""Name of the per-point scalar that carries a segment code through reconstruction."""

_AXES = {"x": 0, "y": 1, "z": 2}


def palette(n: int) -> list[tuple[int, int, int]]:
    """``n`` distinct, muted colours (golden-ratio hues), the same for the same ``n``."""
    out = []
    for i in range(n):
        r, g, b = colorsys.hsv_to_rgb((0.08 + i * 0.618034) % 1.0, 0.45, 0.85)
        out.append((int(r * 255), int(g * 255), int(b * 255)))
    return out


def segments_from_specs(specs: tuple[SegmentSpec, ...]) -> tuple[Segment, ...]:
    """The model's Segment records: code = position in the project file."""
    colours = palette(len(specs))
    return tuple(Segment(code=i, id=s.id, name=s.name, description=s.description,
                         colour=tuple(s.colour) if s.colour else colours[i], material=s.material,
                         period=s.period, notes=s.notes,
                         links=tuple(Link(link.label, link.url) for link in s.links),
                         metadata=tuple(s.metadata.items()))
                 for i, s in enumerate(specs))


def _to_local(values, origin: np.ndarray) -> np.ndarray:
    return np.asarray(values, float) - origin


def rule_planes(rule, origin: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The (point, normal) planes along which a rule's border is cut exactly (halfspace, band)."""
    if isinstance(rule, HalfSpaceRule):
        return [(_to_local(rule.point, origin), np.asarray(rule.normal, float))]
    if isinstance(rule, BandRule):
        axis = np.eye(3)[_AXES[rule.axis]]
        return [(axis * (h - origin[_AXES[rule.axis]]), axis) for h in (rule.min, rule.max) if np.isfinite(h)]
    return []


def rule_mask(rule, mesh: Mesh, origin: np.ndarray) -> np.ndarray:
    """(m,) bool: the faces a rule takes, judged by their centroids (in the file's coordinates)."""
    centre = mesh.vertices[mesh.faces].mean(axis=1) + origin
    if isinstance(rule, HalfSpaceRule):
        return (centre - rule.point) @ np.asarray(rule.normal, float) > 0
    if isinstance(rule, BandRule):
        h = centre[:, _AXES[rule.axis]]
        return (h >= rule.min) & (h < rule.max)
    if isinstance(rule, PlaneRule):
        n = np.asarray(rule.normal, float) / np.linalg.norm(rule.normal)
        near = np.abs((centre - rule.point) @ n) <= rule.thickness / 2
        tri = mesh.vertices[mesh.faces]
        fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        fn /= np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-300)
        return near & (np.abs(fn @ n) >= np.cos(np.radians(rule.max_angle)))
    if isinstance(rule, BoxRule):
        return np.all((centre >= rule.min) & (centre <= rule.max), axis=1)
    if isinstance(rule, CylinderRule):
        axis = np.asarray(rule.axis, float) / np.linalg.norm(rule.axis)
        rel = centre - rule.point
        along = rel @ axis
        radial = np.linalg.norm(rel - along[:, None] * axis, axis=1)
        return (radial <= rule.radius) & (along >= rule.min) & (along <= rule.max)
    if isinstance(rule, SphereRule):
        return np.linalg.norm(centre - rule.centre, axis=1) <= rule.radius
    raise TypeError(f"unknown rule {rule!r}")


def labels_from_points(surface: Mesh, cloud: Mesh, values: np.ndarray) -> np.ndarray:
    """(m,) int32: for each face of ``surface``, the value of the cloud point nearest its centroid."""
    _, nearest = cKDTree(cloud.vertices).query(surface.vertices[surface.faces].mean(axis=1), workers=-1)
    return np.asarray(values)[nearest].astype(np.int32)


def _face_values_from_vertices(mesh: Mesh, values: np.ndarray) -> np.ndarray:
    """(m,) int32: a per-vertex label turned per face (the value at least two corners share, else the
    first corner's)."""
    v = np.rint(values[mesh.faces]).astype(np.int64)
    return np.where(v[:, 1] == v[:, 2], v[:, 1], v[:, 0]).astype(np.int32)


def _by_rules(mesh: Mesh, specs, settings, origin, source: Path) -> Mesh:
    if settings.cut:
        for spec in specs:
            for point, normal in (rule_planes(spec.rule, origin) if spec.rule is not None else []):
                mesh = cut_by_plane(mesh, point, normal)
    labels = np.full(mesh.n_faces, -1, np.int32)
    for code, spec in enumerate(specs):
        if spec.rule is None:
            continue
        where = f"segments.{code}.rule"
        mask = rule_mask(spec.rule, mesh, origin)
        if not mask.any():
            warnings.warn(f"{source}: {where} ({spec.id}) selects no face", PublisherWarning, stacklevel=3)
            continue
        taken = labels[mask] >= 0
        if taken.any():
            others = sorted({specs[c].id for c in np.unique(labels[mask][taken])})
            warnings.warn(f"{source}: {where} ({spec.id}) overlaps {', '.join(others)} on {int(taken.sum())} "
                          "faces; the earlier segment keeps them", PublisherWarning, stacklevel=3)
        labels[mask & (labels < 0)] = code
    return mesh.with_(labels=_fill_rest(labels, specs, source, "no rule takes them"))


def _fill_rest(labels: np.ndarray, specs, source: Path, why: str) -> np.ndarray:
    missing = labels < 0
    if missing.any():
        rest = [i for i, s in enumerate(specs) if s.selector == "rest"]
        if not rest:
            raise ConfigError(f"{int(missing.sum()):,} faces belong to no segment ({why}); add a segment "
                              "without input, rule or labels to take them", path=source, where="segments")
        labels = np.where(missing, rest[0], labels)
    return labels


def _by_labels(mesh: Mesh, raw: np.ndarray, specs, attribute: str, source: Path) -> Mesh:
    table = {value: code for code, spec in enumerate(specs) for value in spec.labels}
    values = np.unique(raw)
    unknown = [int(v) for v in values if int(v) not in table]
    has_rest = any(s.selector == "rest" for s in specs)
    if unknown and not has_rest:
        shown = ", ".join(map(str, unknown[:10])) + (" ..." if len(unknown) > 10 else "")
        raise ConfigError(f"label values {shown} of {attribute!r} are in no segment's labels table",
                          path=source, where="segments")
    for code, spec in enumerate(specs):
        absent = [v for v in spec.labels if v not in set(values.tolist())]
        if absent:
            warnings.warn(f"{source}: segments.{code}.labels ({spec.id}): no face has label "
                          f"{', '.join(map(str, absent))}", PublisherWarning, stacklevel=3)
    lookup = np.full(int(values.max()) - int(values.min()) + 1, -1, np.int32)
    for value, code in table.items():
        if values.min() <= value <= values.max():
            lookup[value - int(values.min())] = code
    labels = lookup[raw - int(values.min())]
    return mesh.with_(labels=_fill_rest(labels, specs, source, "their label is in no table"))


def raw_labels(mesh: Mesh, attribute: str, cloud: Mesh | None, source: Path) -> np.ndarray:
    """(m,) int64 label attribute values per face: per-face labels, a per-vertex scalar of the mesh,
    or a per-point scalar of the cloud it was reconstructed from."""
    holder = cloud if cloud is not None else mesh
    if attribute in holder.vertex_scalars:
        values = holder.vertex_scalars[attribute]
        if cloud is not None:
            return labels_from_points(mesh, cloud, np.rint(values)).astype(np.int64)
        return _face_values_from_vertices(mesh, values).astype(np.int64)
    if attribute == "label" and cloud is None:
        return mesh.labels.astype(np.int64)
    known = ", ".join(sorted(holder.vertex_scalars)) or "none"
    raise ConfigError(f"the input has no label attribute {attribute!r} (per-vertex fields: {known})",
                      path=source, where="segmentation.attribute")


def segment_model(mesh: Mesh, project: Project, origin: np.ndarray, cloud: Mesh | None = None,
                  source: Path | None = None) -> tuple[Mesh, tuple[Segment, ...]]:
    """The full mesh with one segment code per face, and the segments' records.

    mesh : the full-resolution surface (its labels are per-file codes when segments have inputs)
    origin : (3,) the scan's origin (rules are written in the file's coordinates)
    cloud : the point cloud the surface was reconstructed from, if any (per-point labels live there)
    """
    from ..publication import default_segments

    specs, settings = project.segments, project.segmentation
    source = source or Path("publisher.toml")
    if not specs:
        return mesh, default_segments(mesh.labels)
    mode = specs[0].selector if specs[0].selector == "input" else (
        "labels" if any(s.selector == "labels" for s in specs) else "rule")
    if mode == "input":
        if cloud is not None and POINT_LABEL in cloud.vertex_scalars:
            mesh = mesh.with_(labels=labels_from_points(mesh, cloud, cloud.vertex_scalars[POINT_LABEL]))
    elif mode == "labels":  # the project's validation refuses rules mixed with label tables
        mesh = _by_labels(mesh, raw_labels(mesh, settings.attribute, cloud, source), specs,
                          settings.attribute, source)
    else:
        mesh = _by_rules(mesh, specs, settings, origin, source)
    return mesh, segments_from_specs(specs)
