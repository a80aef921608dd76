"""The bytes u3d writes, pinned: sha1 of encodes of deterministic synthetic meshes made here.

A refactor of the coder, the progressive kernel or the block writers must keep every byte; a
deliberate change to the format updates SHA1 (run this file as a script to print the new values,
and say why in the commit). benchmarks/u3d_bytes.py does the same over the shared real scans.
The meshes use integer arithmetic and exact binary fractions only, so they are the same on
every platform. Every encode is pinned in both block layouts: "sdk" (the default) and "single"
(whose bytes are those of the encoder before the layout was added).
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

import u3d
from u3d.pieces import split_compact

SHA1 = {
    "sdk progressive": "c64b0fcf9eaf8d94dcb18172826458d47ce4728c",
    "single progressive": "e77ba485b2caa42559902ddd83237715e7a64bf0",
    "sdk progressive colours": "fffa02997865d0995cfa7fdd7e5a79c63aac9922",
    "single progressive colours": "48174f119c5b07a4066b2b95804e183e138c5df7",
    "sdk progressive uvs": "df162a0f1e8295cb018a3ee3980211db36cca7f9",
    "single progressive uvs": "a3fbdc18ed3c72e69762fc73de70c11df1aafd7e",
    "sdk progressive colours uvs": "06009af74eaf85e3bf8e12a1ac33ffe637396c55",
    "single progressive colours uvs": "757d8adce6dea813430e9a6cc493eddf6dcbf25e",
    "sdk progressive pieces": "e279535490dba8473f692d48afac2c24726d47d1",
    "single progressive pieces": "91b542c1330ca8a733d1c996bbd58f96ce5ca559",
    "sdk base normals colours": "ae5c0485488bc607d80a32ae1fb3b4d8813ad725",
    "single base normals colours": "191bce17e18867cc6bb10e91589ecc4cfee5d6fa",
    "sdk base uvs": "ba2ef85adf5ea6e623720bc4d876d8d544379a1a",
    "single base uvs": "19fca3e153f487ee2e47589b39e3d2360a5039ad",
    "sdk progressive colours uvs, two blocks": "73f7d13e742a3abfca724bd81b6bae2f029c9a83",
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
    """"<layout> <name>" -> the bytes of that encode."""
    m = _surface()
    big = _surface(48, 3)  # 4,803 vertices: two blocks of updates in the "sdk" layout
    step = u3d.Progressive(2.0**-12)
    only = lambda **kw: u3d.Mesh(m.positions, m.faces, **kw)  # noqa: E731
    one = lambda mesh: _scene([u3d.Model("x", mesh, "s")], mesh.colors is not None)  # noqa: E731
    pieces = split_compact(only(colors=m.colors, uvs=m.uvs), 150)
    out = {}
    for layout in ("sdk", "single"):
        enc = lambda scene, layout=layout, **kw: u3d.encode(scene, layout=layout, **kw)  # noqa: E731
        out |= {f"{layout} {name}": data for name, data in {
            "progressive": enc(one(only()), progressive=step),
            "progressive colours": enc(one(only(colors=m.colors)), progressive=step),
            "progressive uvs": enc(one(only(uvs=m.uvs)), progressive=step),
            "progressive colours uvs": enc(one(only(colors=m.colors, uvs=m.uvs)), progressive=step),
            "progressive pieces": enc(
                _scene([u3d.Model(f"x-{i}", p, "s", parent="x") for i, p in enumerate(pieces)], True, "x"),
                progressive=step),
            "base normals colours": enc(one(only(normals=m.normals, colors=m.colors))),
            "base uvs": enc(one(only(uvs=m.uvs))),
        }.items()}
    out["sdk progressive colours uvs, two blocks"] = u3d.encode(
        one(u3d.Mesh(big.positions, big.faces, colors=big.colors, uvs=big.uvs)), progressive=step)
    return out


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
        assert (n > 0) == (name.split()[1] == "progressive"), name


if __name__ == "__main__":
    for k, v in encodes().items():
        print(f"    {k!r}: {hashlib.sha1(v).hexdigest()!r},")
