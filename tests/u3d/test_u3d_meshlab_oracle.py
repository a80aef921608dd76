"""An outside oracle for the progressive decoder: U3D files written by pymeshlab (the reference SDK).

Our encoder and decoder share one kernel, so a misreading of clause 9.6.1.3 shared by both cannot
fail a round trip; the SDK's writer is independent of it. pymeshlab writes progressive-only files
(no base mesh, minimum resolution 0) with positions as (-x, z, y) at position quality 500 and
colours per corner, in a vertex order of its own; the files are made here, at test time, in a
child process (every second U3D save in one process fails) with the en_US.UTF-8 locale it needs.
The same files are the reference for the block sequence encode's default ("sdk") layout writes.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import u3d
from u3d.blocks import read_blocks
from u3d.records import (
    BaseMesh,
    LitTextureShader,
    MaterialBlock,
    MeshDeclaration,
    ModifierChain,
    PriorityUpdate,
    ProgressiveMesh,
)

_SAVE = r"""
import sys, numpy as np, pymeshlab
a = np.load(sys.argv[1])
kw = dict(vertex_matrix=a["positions"], face_matrix=a["faces"])
if "colors" in a:
    kw["v_color_matrix"] = a["colors"]
ms = pymeshlab.MeshSet(); ms.set_verbosity(False); ms.add_mesh(pymeshlab.Mesh(**kw))
m = ms.current_mesh()  # the mesh as MeshLab holds it (float32 positions, 8-bit colours)
np.savez(sys.argv[3], positions=m.vertex_matrix(), faces=m.face_matrix(), colors=m.vertex_color_matrix())
ms.save_current_mesh(sys.argv[2], save_vertex_color="colors" in a)
"""


def _surface(k: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A (k + 1)^2-vertex height field, jittered, with the diagonals of its squares chosen at random."""
    rng = np.random.default_rng(seed)
    xs, ys = np.meshgrid(np.arange(k + 1.0), np.arange(k + 1.0))
    z = 2.0 * np.sin(xs / 5.0) * np.cos(ys / 7.0)
    pos = np.c_[xs.ravel(), ys.ravel(), z.ravel()] * 0.05 + rng.normal(0, 0.01, ((k + 1) ** 2, 3))
    i = np.arange(k * (k + 1)).reshape(k, k + 1)[:, :k].ravel()
    flip = rng.random(len(i)) < 0.5
    a = np.where(flip[:, None], np.c_[i, i + 1, i + k + 2], np.c_[i, i + 1, i + k + 1])
    b = np.where(flip[:, None], np.c_[i, i + k + 2, i + k + 1], np.c_[i + 1, i + k + 2, i + k + 1])
    return pos, np.r_[a, b].astype(np.int32)


@pytest.fixture(scope="module")
def meshlab(tmp_path_factory):
    """save(name, positions, faces, colors=None) -> (path of pymeshlab's .u3d, its source arrays)."""
    pytest.importorskip("pymeshlab")
    tmp = tmp_path_factory.mktemp("meshlab")
    loc = tmp / "locale"
    loc.mkdir()
    made = subprocess.run(["localedef", "-i", "en_US", "-f", "UTF-8", str(loc / "en_US.UTF-8")],
                          capture_output=True)
    if not (loc / "en_US.UTF-8").exists():
        pytest.skip(f"localedef could not make the en_US.UTF-8 locale pymeshlab needs: {made.stderr[-99:]!r}")
    env = dict(os.environ, LOCPATH=str(loc), LANG="en_US.UTF-8", LC_ALL="en_US.UTF-8")

    def save(name: str, positions: np.ndarray, faces: np.ndarray, colors: np.ndarray | None = None):
        given, out, held = tmp / f"{name}-in.npz", tmp / f"{name}.u3d", tmp / f"{name}-held.npz"
        arrays = dict(positions=positions, faces=faces) | ({} if colors is None else {"colors": colors})
        np.savez(given, **arrays)
        run = subprocess.run([sys.executable, "-c", _SAVE, str(given), str(out), str(held)], env=env,
                             capture_output=True, text=True)
        assert run.returncode == 0 and out.exists(), run.stderr[-2000:]
        return out, dict(np.load(held))

    return save


def _coloured(k: int = 24, seed: int = 1):
    pos, faces = _surface(k, seed)
    rng = np.random.default_rng(seed + 1)
    rgb = np.clip(np.c_[128 + 120 * np.sin(pos[:, 0] * 9), 128 + 120 * np.cos(pos[:, 1] * 7),
                        rng.integers(0, 256, len(pos))], 0, 255).round()
    return pos, faces, np.c_[rgb / 255.0, np.ones(len(pos))]


def _match(decoded: u3d.DecodedMesh, source: dict) -> np.ndarray:
    """For each decoded vertex, the source vertex it is (MeshLab's (-x, z, y), within half a step)."""
    p = source["positions"].astype(np.float64)
    stored = np.c_[-p[:, 0], p[:, 2], p[:, 1]]
    got = decoded.positions.astype(np.float64)
    dist = np.abs(got[:, None, :] - stored[None, :, :]).max(axis=2)
    which = dist.argmin(axis=1)
    half = decoded.declaration.position_iq / 2
    assert dist[np.arange(len(got)), which].max() <= half * 1.001 + 1e-6, "a position is off by > step / 2"
    assert len(np.unique(which)) == len(p)
    return which


def _same_faces(a: np.ndarray, b: np.ndarray) -> bool:
    """The same triangles with the same orientation (any first corner)."""
    def canonical(f):
        r = np.argmin(f, axis=1)
        return {tuple(row) for row in np.stack([np.take_along_axis(f, ((r + i) % 3)[:, None], 1)[:, 0]
                                                for i in range(3)], axis=1)}
    return len(a) == len(b) and canonical(a) == canonical(b)


def test_meshlab_progressive_file_decodes_to_its_source(meshlab):
    path, source = meshlab("coloured", *_coloured())
    f = u3d.decode(path.read_bytes())
    (mesh,) = f.meshes.values()
    assert mesh.stored_base is None and mesh.declaration.min_resolution == 0
    n, m = len(source["positions"]), len(source["faces"])
    assert mesh.counts["positions"] == n and mesh.counts["faces"] == m
    which = _match(mesh, source)
    assert _same_faces(which[mesh.faces], source["faces"].astype(np.int64))
    # colours per corner: each decoded corner's colour is its source vertex's, within half a step
    base = mesh.base
    assert base.corner_diffuse.shape == (m, 3) and (base.corner_diffuse >= 0).all()
    got = base.diffuse[base.corner_diffuse]
    want = source["colors"][which[mesh.faces]]
    assert np.abs(got - want).max() <= mesh.declaration.diffuse_iq / 2 * 1.001 + 1e-6


def test_meshlab_geometry_only_file_decodes_to_its_source(meshlab):
    pos, faces = _surface(31, 5)
    path, source = meshlab("geometry", pos, faces)
    (mesh,) = u3d.decode(path.read_bytes()).meshes.values()
    assert mesh.counts["diffuse"] == 0
    which = _match(mesh, source)
    assert _same_faces(which[mesh.faces], source["faces"].astype(np.int64))


def _dump(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "u3d", "dump", str(path)], capture_output=True, text=True)


def test_dump_lists_the_mesh_of_a_meshlab_file(meshlab):
    path, source = meshlab("dumped", *_coloured(12, 3))
    run = _dump(path)
    assert run.returncode == 0, run.stderr
    n, m = len(source["positions"]), len(source["faces"])
    assert f"mesh 'MyVcgMesh01': {n} positions, {m} faces, 0 normals, {3 * m} diffuse colours" in run.stdout
    assert f"resolution 0..{n}" in run.stdout


def test_dump_refuses_an_unknown_modifier_chain_type(meshlab, tmp_path):
    path, _ = meshlab("chains", *_surface(6, 2))
    data = bytearray(path.read_bytes())
    rec, offset = next((r, o) for r, o in read_blocks(bytes(data)) if isinstance(r, ModifierChain))
    at = offset + 12 + 2 + len(rec.name.encode())  # the U32 chain type after the block header and the name
    assert int.from_bytes(data[at:at + 4], "little") == rec.chain_type
    data[at:at + 4] = (7).to_bytes(4, "little")
    bad = tmp_path / "chain7.u3d"
    bad.write_bytes(bytes(data))
    run = _dump(bad)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "modifier chain type 7" in run.stderr
    assert f"at byte {at}" in run.stderr


def _continuations(data: bytes) -> list[tuple]:
    """The blocks after the last declaration block: ("priority", p), (kind, start, end) for
    progressive blocks, (kind,) for others; MeshLab's header's declaration size cannot say
    where they start (it reads 36)."""
    blocks = [rec for rec, _ in read_blocks(data)]
    last = max(i for i, rec in enumerate(blocks) if isinstance(rec, (ModifierChain, LitTextureShader, MaterialBlock)))
    out = []
    for rec in blocks[last + 1:]:
        if isinstance(rec, PriorityUpdate):
            out.append(("priority", rec.priority))
        elif isinstance(rec, ProgressiveMesh):
            out.append(("ProgressiveMesh", rec.start_resolution, rec.end_resolution))
        else:
            out.append((type(rec).__name__,))
    return out


def test_our_file_has_the_block_sequence_of_the_sdks_own_writer(meshlab):
    """pymeshlab (the SDK's writer) and encode write the same mesh as the same sequence: priority
    0 after the header, the declarations (minimum resolution 0), then three blocks of at most
    4,096 updates from resolution 0, each after its priority update (256, 512, 768)."""
    pos, faces = _surface(100, 9)  # 10,201 positions
    path, source = meshlab("blocks", pos, faces)
    theirs = path.read_bytes()
    (their_decl,) = [b for rec, _ in read_blocks(theirs) if isinstance(rec, ModifierChain) for b in rec.blocks
                     if isinstance(b, MeshDeclaration)]
    mesh = u3d.Mesh(source["positions"].astype(np.float32), source["faces"].astype(np.int64))
    scene = u3d.Scene((u3d.Model("m", mesh, "s"),), (u3d.Shader("s", "m"),), (u3d.Material("m"),))
    ours = u3d.encode(scene, progressive=u3d.Progressive(their_decl.position_iq))
    n = len(pos)
    expected = [("priority", 256), ("ProgressiveMesh", 0, 4096), ("priority", 512), ("ProgressiveMesh", 4096, 8192),
                ("priority", 768), ("ProgressiveMesh", 8192, n)]
    assert _continuations(theirs) == expected
    assert _continuations(ours) == expected
    for data in (theirs, ours):
        blocks = [rec for rec, _ in read_blocks(data)]
        assert blocks[1] == PriorityUpdate(0)
        assert not any(isinstance(rec, BaseMesh) for rec in blocks)
        (decl,) = [b for rec in blocks if isinstance(rec, ModifierChain) for b in rec.blocks
                   if isinstance(b, MeshDeclaration)]
        assert (decl.min_resolution, decl.max_resolution) == (0, n)
    (got,) = u3d.decode(theirs).meshes.values()
    assert got.counts["positions"] == n
