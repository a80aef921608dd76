"""Test surfaces shared by the decimation tests."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from publisher.model import Mesh


def wavy_column(holes: int = 0) -> Mesh:
    """A wavy open cylinder 6 tall along y (its longest axis), radius about 0.5, 96,000 faces, labelled
    by y > 1 (two segments); ``holes`` small holes punched at random (each the faces within 0.035 of a
    vertex, as the trim leaves them in a reconstruction's noise)."""
    around, rows = 240, 200
    theta = np.linspace(0, 2 * np.pi, around, endpoint=False)
    tt, yy = np.meshgrid(theta, np.linspace(-3.0, 3.0, rows + 1))
    r = 0.5 + 0.02 * np.sin(7 * tt) * np.cos(5 * yy)
    v = np.stack([(r * np.cos(tt)).ravel(), yy.ravel(), (r * np.sin(tt)).ravel()], axis=1)
    i, j = np.meshgrid(np.arange(rows), np.arange(around), indexing="ij")
    a, b = i * around + j, i * around + (j + 1) % around
    c, d = a + around, b + around
    f = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    if holes:
        centres = v[np.random.default_rng(1).choice(len(v), holes, replace=False)]
        distance, _ = cKDTree(centres).query(v[f].mean(axis=1))
        f = f[distance > 0.035]
        used = np.unique(f)
        remap = np.full(len(v), -1)
        remap[used] = np.arange(len(used))
        v, f = v[used], remap[f]
    labels = (v[f].mean(axis=1)[:, 1] > 1.0).astype(np.int32)
    return Mesh(v, f.astype(np.int32), labels=labels)
