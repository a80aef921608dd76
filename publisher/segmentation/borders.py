"""Segment borders through decimation: cut the mesh apart along them, then weld it back.

Before a level is decimated its borders are thinned to a power of the level's share of faces
(``publisher.stages.lods.BORDER_EXPONENT``): :func:`simplify_borders` collapses border vertices into
border neighbours, so the borders that remain are made of the full mesh's own border vertices.

Split along the borders, every segment's border becomes a mesh boundary; MeshLab's quadric edge
collapse with ``preserveboundary`` never moves or removes a boundary vertex, so after decimation both
sides of every border still have exactly the full mesh's border vertices, and welding by exact position
joins them again. No crack can open, at any level.
"""

from __future__ import annotations

import numpy as np

from ..model import Mesh

__all__ = ["split_at_borders", "weld", "border_vertices", "simplify_borders"]


def split_at_borders(mesh: Mesh) -> Mesh:
    """A copy where each vertex shared by faces of k segments is k vertices, one per segment."""
    if mesh.is_point_cloud or np.all(mesh.labels == mesh.labels[0]):
        return mesh
    corner_vertex = mesh.faces.ravel()
    corner_label = np.repeat(mesh.labels, 3)
    pairs = np.stack([corner_vertex, corner_label], axis=1)
    unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
    source = unique[:, 0]
    return Mesh(vertices=mesh.vertices[source], faces=inverse.reshape(-1, 3).astype(np.int32),
                colors=None if mesh.colors is None else mesh.colors[source],
                normals=None if mesh.normals is None else mesh.normals[source],
                uvs=mesh.uvs, texture=mesh.texture, labels=mesh.labels,
                vertex_scalars={k: v[source] for k, v in mesh.vertex_scalars.items()})


def weld(mesh: Mesh) -> Mesh:
    """Merge vertices at exactly the same position (the first one's attributes are kept); faces that
    become degenerate are dropped."""
    unique, first, inverse = np.unique(mesh.vertices, axis=0, return_index=True, return_inverse=True)
    if len(unique) == mesh.n_vertices:
        return mesh
    order = np.argsort(first)                   # keep the vertices in their original order
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    keep_index = first[order]
    faces = rank[inverse.ravel()][mesh.faces]
    good = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return Mesh(vertices=mesh.vertices[keep_index], faces=faces[good].astype(np.int32),
                colors=None if mesh.colors is None else mesh.colors[keep_index],
                normals=None if mesh.normals is None else mesh.normals[keep_index],
                uvs=None if mesh.uvs is None else mesh.uvs[good], texture=mesh.texture,
                labels=mesh.labels[good],
                vertex_scalars={k: v[keep_index] for k, v in mesh.vertex_scalars.items()})


def border_vertices(mesh: Mesh) -> np.ndarray:
    """(k,) int indices of vertices used by faces of more than one segment."""
    corner_vertex = mesh.faces.ravel()
    corner_label = np.repeat(mesh.labels, 3)
    lo = np.full(mesh.n_vertices, np.iinfo(np.int32).max)
    hi = np.full(mesh.n_vertices, np.iinfo(np.int32).min)
    np.minimum.at(lo, corner_vertex, corner_label)
    np.maximum.at(hi, corner_vertex, corner_label)
    return np.flatnonzero((lo != hi) & (hi > np.iinfo(np.int32).min))


def _edge_table(faces: np.ndarray):
    """Unique undirected edges of ``faces``: (k, 2) edges, (3m,) edge index of every face corner edge
    (corner c's edge runs from corner c to corner c+1), (k,) face counts."""
    directed = np.stack([faces, np.roll(faces, -1, axis=1)], axis=2).reshape(-1, 2)
    edges, inverse, counts = np.unique(np.sort(directed, axis=1), axis=0, return_inverse=True,
                                       return_counts=True)
    return edges, inverse.ravel(), counts


def _collapse_round(vertices: np.ndarray, faces: np.ndarray, labels: np.ndarray, budget: int):
    """One round of independent border-vertex collapses on the faces touching the borders.

    Returns new (faces, labels) and how many vertices were removed.
    """
    m = len(faces)
    edges, corner_edge, counts = _edge_table(faces)
    # the two labels of each edge: min and max over the faces using it
    edge_face = np.repeat(np.arange(m), 3)
    lo = np.full(len(edges), np.iinfo(np.int32).max)
    hi = np.full(len(edges), np.iinfo(np.int32).min)
    np.minimum.at(lo, corner_edge, labels[edge_face])
    np.maximum.at(hi, corner_edge, labels[edge_face])
    border = (counts == 2) & (lo != hi)
    n = len(vertices)
    border_degree = np.bincount(edges[border].ravel(), minlength=n)
    open_vertex = np.zeros(n, bool)
    open_vertex[edges[counts != 2].ravel()] = True   # mesh boundary or non-manifold: keep
    # a vertex inside a chain: two border edges, exactly two labels around it, not on a boundary
    vlo = np.full(n, np.iinfo(np.int32).max)
    vhi = np.full(n, np.iinfo(np.int32).min)
    np.minimum.at(vlo, faces.ravel(), np.repeat(labels, 3))
    np.maximum.at(vhi, faces.ravel(), np.repeat(labels, 3))
    nlabels_ok = np.zeros(n, bool)
    used = vhi > np.iinfo(np.int32).min
    # exactly two labels: every face label is lo or hi
    corner_label = np.repeat(labels, 3)
    odd = (corner_label != vlo[faces.ravel()]) & (corner_label != vhi[faces.ravel()])
    third = np.zeros(n, bool)
    third[faces.ravel()[odd]] = True
    nlabels_ok[used] = (vlo[used] != vhi[used]) & ~third[used]
    candidate = (border_degree == 2) & ~open_vertex & nlabels_ok
    if not candidate.any():
        return faces, labels, 0
    # the two border neighbours of each candidate
    be = edges[border]
    ends = np.concatenate([be, be[:, ::-1]])           # (v, neighbour) both ways
    ends = ends[candidate[ends[:, 0]]]
    ends = ends[np.argsort(ends[:, 0], kind="stable")]
    v = ends[0::2, 0]
    a, b = ends[0::2, 1], ends[1::2, 1]
    # cost: distance of v from the straight border a-b that replaces it
    pa, pb, pv = vertices[a], vertices[b], vertices[v]
    ab = pb - pa
    t = np.clip(((pv - pa) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
    cost = np.linalg.norm(pa + t[:, None] * ab - pv, axis=1)
    order = np.argsort(cost, kind="stable")[:budget]
    v, a, cost = v[order], a[order], cost[order]
    # independent set: a vertex collapses only if it has the lowest cost among the candidates of every
    # face around it (so no two collapsing vertices share a face, and no target collapses itself)
    key = np.full(n, np.inf)
    key[v] = cost + np.arange(len(v)) * 1e-300
    face_key = key[faces]
    face_min = face_key.min(axis=1)
    winner = np.ones(n, bool)
    loses = (face_key > face_min[:, None]) & np.isfinite(face_key)
    winner[faces[loses]] = False
    chosen = winner[v]
    v, a = v[chosen], a[chosen]
    # collapse v -> a; faces holding both become degenerate and go
    target = np.arange(n)
    target[v] = a
    new_faces = target[faces]
    # refuse collapses that flip a face (checked per face, the whole collapse of a vertex is undone)
    before = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    after = np.cross(vertices[new_faces[:, 1]] - vertices[new_faces[:, 0]],
                     vertices[new_faces[:, 2]] - vertices[new_faces[:, 0]])
    degenerate = (new_faces[:, 0] == new_faces[:, 1]) | (new_faces[:, 1] == new_faces[:, 2]) | \
                 (new_faces[:, 0] == new_faces[:, 2])
    flipped = ((before * after).sum(1) <= 0) & ~degenerate
    if flipped.any():
        bad = np.zeros(n, bool)
        bad[faces[flipped].ravel()] = True
        undo = bad[v]
        target[v[undo]] = v[undo]
        new_faces = target[faces]
        degenerate = (new_faces[:, 0] == new_faces[:, 1]) | (new_faces[:, 1] == new_faces[:, 2]) | \
                     (new_faces[:, 0] == new_faces[:, 2])
        removed = int((~undo).sum())
    else:
        removed = len(v)
    return new_faces[~degenerate], labels[~degenerate], removed


def simplify_borders(mesh: Mesh, keep: int) -> Mesh:
    """Remove segment-border vertices (collapsing each into a border neighbour) until about ``keep``
    remain, the ones whose removal bends the border least first.

    The kept border vertices are the full mesh's own, at their exact positions (so a cut still lies on
    its plane), both sides of a border keep sharing them, and mesh boundaries and the points where
    three segments meet are never touched. Works on the faces around the borders only.
    """
    border = border_vertices(mesh)
    if len(border) <= keep or mesh.is_point_cloud:
        return mesh
    is_border = np.zeros(mesh.n_vertices, bool)
    is_border[border] = True
    touch = is_border[mesh.faces].any(axis=1)
    faces, labels = mesh.faces[touch], mesh.labels[touch]
    remaining = len(border)
    for _ in range(64):
        if remaining <= keep:
            break
        faces, labels, removed = _collapse_round(mesh.vertices, faces, labels, remaining - keep)
        if removed == 0:
            break
        remaining -= removed
    faces_all = np.concatenate([mesh.faces[~touch], faces])
    labels_all = np.concatenate([mesh.labels[~touch], labels])
    used = np.zeros(mesh.n_vertices, bool)
    used[faces_all.ravel()] = True
    remap = np.cumsum(used) - 1
    return Mesh(vertices=mesh.vertices[used], faces=remap[faces_all].astype(np.int32),
                colors=None if mesh.colors is None else mesh.colors[used],
                normals=None if mesh.normals is None else mesh.normals[used], labels=labels_all,
                vertex_scalars={k: val[used] for k, val in mesh.vertex_scalars.items()})
