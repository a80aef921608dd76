"""Automatic segment proposals for a person to name and edit: principal planes by RANSAC, region
growing on face normals, connected components.

Each method returns a :class:`Proposal`: one label per face (0..k-1, the largest part first) and a
short description of every part (its share of the area and, for planes, the plane). Nothing here is
final: ``publisher segment`` writes the proposal as a labelled PLY and a segment table in TOML.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..model import Mesh

__all__ = ["Part", "Proposal", "ransac_planes", "region_growing", "components", "face_adjacency"]


@dataclass(frozen=True)
class Part:
    """One proposed part: its faces' share of the area, and the plane (normal, offset) if it is one."""

    label: int
    faces: int
    area_share: float
    normal: tuple[float, float, float] | None = None
    offset: float | None = None
    description: str = ""


@dataclass(frozen=True)
class Proposal:
    """labels : (m,) int32, 0..k-1, largest part first; parts : one per label."""

    method: str
    labels: np.ndarray
    parts: tuple[Part, ...]


def _face_frames(mesh: Mesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(m, 3) centroids, (m, 3) unit normals and (m,) areas."""
    tri = mesh.vertices[mesh.faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(cross, axis=1)
    normals = cross / np.maximum(length, 1e-300)[:, None]
    return tri.mean(axis=1), normals, length / 2


def _ordered(method: str, raw: np.ndarray, area: np.ndarray, min_share: float, planes=None) -> Proposal:
    """Relabel so the largest part is 0; parts under ``min_share`` of the area join a last "rest" part."""
    total = area.sum()
    valid = raw >= 0
    ids, inverse = np.unique(raw[valid], return_inverse=True)
    share = np.bincount(inverse, weights=area[valid], minlength=len(ids)) / total
    keep = share >= min_share
    order = np.argsort(-share[keep], kind="stable")
    kept_ids = ids[keep][order]
    lookup = {int(i): k for k, i in enumerate(kept_ids)}
    rest = len(kept_ids)
    labels = _map_labels(raw, lookup, rest)
    parts = []
    for k, i in enumerate(kept_ids):
        mask = labels == k
        plane = planes[int(i)] if planes is not None else None
        parts.append(Part(label=k, faces=int(mask.sum()), area_share=float(area[mask].sum() / total),
                          normal=None if plane is None else tuple(float(x) for x in plane[0]),
                          offset=None if plane is None else float(plane[1])))
    if (labels == rest).any():
        mask = labels == rest
        parts.append(Part(label=rest, faces=int(mask.sum()), area_share=float(area[mask].sum() / total),
                          description="everything else"))
    return Proposal(method, labels, tuple(parts))


def _map_labels(raw: np.ndarray, lookup: dict[int, int], rest: int) -> np.ndarray:
    """(m,) int32 ``lookup[raw]``, ``rest`` for values not in it (unassigned -1 included)."""
    if not len(raw):
        return raw.astype(np.int32)
    lo = int(raw.min())
    table = np.full(int(raw.max()) - lo + 1, rest, np.int32)
    for key, value in lookup.items():
        table[key - lo] = value
    return table[raw - lo]


def ransac_planes(mesh: Mesh, *, max_planes: int = 8, distance: float = 0.01, max_angle: float = 20.0,
                  min_share: float = 0.02, iterations: int = 400, sample: int = 30_000,
                  seed: int = 0) -> Proposal:
    """Principal planes, found one after another by RANSAC on the faces' centroids and normals.

    A plane's inliers are split into connected pieces: each piece holding ``min_share`` of the area
    becomes a part (a wall, a floor), smaller scattered inliers stay free for later planes or the rest.

    distance : inlier distance as a fraction of the bounding-box diagonal
    max_angle : largest angle (degrees) between an inlier face's normal and the plane's (either way)
    min_share : a plane must hold at least this share of the area, or the search stops
    iterations : hypotheses per plane (drawn in one batch, scored on ``sample`` area-weighted faces)
    """
    rng = np.random.default_rng(seed)
    centres, normals, area = _face_frames(mesh)
    tol = distance * mesh.diagonal()
    cos_max = np.cos(np.radians(max_angle))
    raw = np.full(mesh.n_faces, -1, np.int64)
    planes = []
    free = np.ones(mesh.n_faces, bool)
    total = area.sum()
    pairs = face_adjacency(mesh)
    for _index in range(max_planes):
        candidates = np.flatnonzero(free)
        if len(candidates) < 3:
            break
        weights = area[candidates] / area[candidates].sum()
        probe = rng.choice(candidates, size=min(sample, len(candidates)), p=weights)
        triples = rng.choice(candidates, size=(iterations, 3), p=weights)
        p0, p1, p2 = centres[triples[:, 0]], centres[triples[:, 1]], centres[triples[:, 2]]
        n = np.cross(p1 - p0, p2 - p0)
        length = np.linalg.norm(n, axis=1)
        good = length > 0
        n, p0 = n[good] / length[good, None], p0[good]
        d = -(n * p0).sum(axis=1)
        # score: area of probe faces within tol of the plane and with a parallel normal
        dist = np.abs(centres[probe] @ n.T + d)                        # (sample, hypotheses)
        agree = np.abs(normals[probe] @ n.T) >= cos_max
        score = ((dist <= tol) & agree).sum(axis=0)
        best = int(np.argmax(score))
        normal, offset = n[best], d[best]
        inliers = free & (np.abs(centres @ normal + offset) <= tol) & (np.abs(normals @ normal) >= cos_max)
        if area[inliers].sum() / total < min_share:
            break
        # refine: least-squares plane through the inliers' centroids (area-weighted)
        w = area[inliers]
        c = (centres[inliers] * w[:, None]).sum(0) / w.sum()
        cov = ((centres[inliers] - c) * w[:, None]).T @ (centres[inliers] - c)
        normal = np.linalg.eigh(cov)[1][:, 0]
        offset = -float(normal @ c)
        inliers = free & (np.abs(centres @ normal + offset) <= tol) & (np.abs(normals @ normal) >= cos_max)
        pieces = _connected_pieces(inliers, pairs, area, min_share * total)
        if not pieces:
            free &= ~inliers  # scattered inliers only: never draw this plane again
            continue
        for piece in pieces:
            raw[piece] = len(planes)
            free[piece] = False
            planes.append((normal, offset))
    return _ordered("planes", raw, area, min_share, planes)


def _connected_pieces(mask: np.ndarray, pairs: np.ndarray, area: np.ndarray, min_area: float) -> list[np.ndarray]:
    """Index arrays of the edge-connected pieces of the faces in ``mask`` with at least ``min_area``."""
    inside = mask[pairs[:, 0]] & mask[pairs[:, 1]]
    n = len(mask)
    graph = coo_matrix((np.ones(int(inside.sum()), np.int8), (pairs[inside, 0], pairs[inside, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    comp = np.where(mask, comp, -1)
    ids, inverse = np.unique(comp[mask], return_inverse=True)
    sizes = np.bincount(inverse, weights=area[mask])
    faces = np.flatnonzero(mask)
    return [faces[inverse == k] for k in np.flatnonzero(sizes >= min_area)]


def face_adjacency(mesh: Mesh) -> np.ndarray:
    """(k, 2) int pairs of faces sharing an edge (manifold edges only)."""
    faces = mesh.faces
    directed = np.stack([faces, np.roll(faces, -1, axis=1)], axis=2).reshape(-1, 2)
    keys = np.sort(directed, axis=1)
    order = np.lexsort((keys[:, 1], keys[:, 0]))
    sorted_keys = keys[order]
    same = np.all(sorted_keys[1:] == sorted_keys[:-1], axis=1)
    face_of = order // 3
    return np.stack([face_of[:-1][same], face_of[1:][same]], axis=1)


def region_growing(mesh: Mesh, *, max_angle: float = 12.0, min_share: float = 0.01) -> Proposal:
    """Regions of faces joined across edges where the normal turns by less than ``max_angle`` degrees
    (smooth parts separate at creases: a wall from the floor, a moulding from the shaft)."""
    _, normals, area = _face_frames(mesh)
    pairs = face_adjacency(mesh)
    smooth = (normals[pairs[:, 0]] * normals[pairs[:, 1]]).sum(axis=1) >= np.cos(np.radians(max_angle))
    pairs = pairs[smooth]
    graph = coo_matrix((np.ones(len(pairs), np.int8), (pairs[:, 0], pairs[:, 1])),
                       shape=(mesh.n_faces, mesh.n_faces))
    _, raw = connected_components(graph, directed=False)
    return _ordered("regions", raw.astype(np.int64), area, min_share)


def components(mesh: Mesh, *, min_share: float = 0.001) -> Proposal:
    """Connected pieces of the mesh (faces sharing an edge)."""
    _, _, area = _face_frames(mesh)
    pairs = face_adjacency(mesh)
    graph = coo_matrix((np.ones(len(pairs), np.int8), (pairs[:, 0], pairs[:, 1])),
                       shape=(mesh.n_faces, mesh.n_faces))
    _, raw = connected_components(graph, directed=False)
    return _ordered("components", raw.astype(np.int64), area, min_share)
