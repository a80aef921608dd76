"""The bytes u3d writes, pinned: sha1 of encodes of deterministic synthetic meshes made here.

A refactor of the coder, the progressive kernel or the block writers must keep every byte; a
deliberate change to the format updates SHA1 (run this file as a script to print the new values,
and say why in the commit). benchmarks/u3d_bytes.py does the same over the shared real scans.
The meshes use integer arithmetic and exact binary fractions only, so they are the same on
every platform.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

import u3d
from u3d.pieces import split_compact

SHA1 = {
    "progressive": "e77ba485b2caa42559902ddd83237715e7a64bf0",
    "progressive colours": "48174f119c5b07a4066b2b95804e183e138c5df7",
    "progressive uvs": "a3fbdc18ed3c72e69762fc73de70c11df1aafd7e",
    "progressive colours uvs": "757d8adce6dea813430e9a6cc493eddf6dcbf25e",
    "progressive pieces": "91b542c1330ca8a733d1c996bbd58f96ce5ca559",
    "base normals colours": "191bce17e18867cc6bb10e91589ecc4cfee5d6fa",
    "base uvs": "19fca3e153f487ee2e47589b39e3d2360a5039ad",
}


def _surface(k: int = 18, seed: int = 7) -> u3d.Mesh:
    """Two jittered height fields (random diagonals), an unused vertex and a degenerate face, with
    integer-made normals, 8-bit colours and per-corner UVs on four islands (seams inside)."""
    rng = np.random.default_rng(seed)
    parts, faces, off = [], [], 0
    for shift in (0, k + 3):
        xs, ys = np.meshgrid(np.arange(k + 1), np.arange(k + 1))
        z = rng.integers(-64, 65, xs.size)
        p = np.c_[xs.ravel() * 256 + rng.integers(-40, 41, xs.size) + shift * 256, ys.ravel() * 256, z]
        i = np.arange(k * (k + 1)).reshape(k, k + 1)[:, :k].ravel()
        flip = rng.random(len(i)) < 0.5
        a = np.where(flip[:, None], np.c_[i, i + 1, i + k + 2], np.c_[i, i + 1, i + k + 1])
        b = np.where(flip[:, None], np.c_[i, i + k + 2, i + k + 1], np.c_[i + 1, i + k + 2, i + k + 1])
        parts.append(p)
        faces.append(np.r_[a, b] + off)
        off += len(p)
    parts.append(np.array([[0, 0, 9000]]))  # unused
    pos = (np.concatenate(parts) / 4096.0).astype(np.float32)
    faces = np.concatenate(faces + [np.array([[3, 3, 4]])]).astype(np.int64)
    n = rng.integers(-100, 101, (len(pos), 3)).astype(np.float64) + [0, 0, 400]
    normals = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)
    colors = np.c_[rng.integers(0, 256, (len(pos), 3)), np.full(len(pos), 255)].astype(np.uint8)
    xy = pos[faces][:, :, :2].astype(np.float64)
    island = (faces[:, 0] % 4)[:, None, None] * 0.25
    uvs = (island + (xy - xy.min()) / 64.0 % 0.25).astype(np.float32)
    return u3d.Mesh(pos, faces, normals, colors, uvs)


def _scene(models, colours: bool, group: str | None = None) -> u3d.Scene:
    nodes = ((u3d.Group(group),) if group else ()) + tuple(models)
    return u3d.Scene(nodes, (u3d.Shader("s", "m", vertex_colors=colours),), (u3d.Material("m"),))


def encodes() -> dict:
    """name -> the bytes of that encode."""
    m = _surface()
    step = u3d.Progressive(2.0**-12)
    only = lambda **kw: u3d.Mesh(m.positions, m.faces, **kw)  # noqa: E731
    one = lambda mesh: _scene([u3d.Model("x", mesh, "s")], mesh.colors is not None)  # noqa: E731
    pieces = split_compact(only(colors=m.colors, uvs=m.uvs), 150)
    return {
        "progressive": u3d.encode(one(only()), progressive=step),
        "progressive colours": u3d.encode(one(only(colors=m.colors)), progressive=step),
        "progressive uvs": u3d.encode(one(only(uvs=m.uvs)), progressive=step),
        "progressive colours uvs": u3d.encode(one(only(colors=m.colors, uvs=m.uvs)), progressive=step),
        "progressive pieces": u3d.encode(
            _scene([u3d.Model(f"x-{i}", p, "s", parent="x") for i, p in enumerate(pieces)], True, "x"),
            progressive=step),
        "base normals colours": u3d.encode(one(only(normals=m.normals, colors=m.colors))),
        "base uvs": u3d.encode(one(only(uvs=m.uvs))),
    }


@pytest.fixture(scope="module")
def written() -> dict:
    return {k: hashlib.sha1(v).hexdigest() for k, v in encodes().items()}


@pytest.mark.parametrize("name", sorted(SHA1))
def test_encode_writes_the_pinned_bytes(written, name):
    assert written[name] == SHA1[name]


def test_the_pinned_encodes_are_progressive_where_named():
    from u3d.blocks import read_blocks
    from u3d.records import ProgressiveMesh

    for name, data in encodes().items():
        n = sum(isinstance(r, ProgressiveMesh) for r, _ in read_blocks(data))
        assert (n > 0) == name.startswith("progressive"), name


if __name__ == "__main__":
    for k, v in encodes().items():
        print(f"    {k!r}: {hashlib.sha1(v).hexdigest()!r},")
