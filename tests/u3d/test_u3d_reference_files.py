"""Files written by others: the reference SDK's base-mesh test scenes, and a shared real scan.

The SDK's scenes are not in this repository. Point U3D_REFERENCE_SCENES at the SDK's
Samples/TestScenes folder to run those tests; the expected numbers are what the SDK's own loader
reported for the same files.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from u3d_scenes import grid_mesh

import u3d
from u3d.blocks import read_blocks
from u3d.records import ProgressiveMesh

SCENES = Path(os.environ.get("U3D_REFERENCE_SCENES", "/nonexistent"))
SHARED = Path(__file__).resolve().parents[3] / "shared" / "data"

# file -> {resource: (faces, positions, normals, texcoords, shadings)} as the SDK loader printed
SDK_LOADED = {
    "box_base.u3d": {"LightBoxModel": (12, 8, 36, 0, 1)},
    "plane64x64_base.u3d": {"LightBoxModel": (7938, 4096, 4096, 4096, 1)},
    "surface_base.u3d": {"SurfaceModel": (960, 482, 2880, 0, 1)},
    "shading2_base.u3d": {"LightBoxModel": (12, 8, 36, 3, 2)},
}


@pytest.mark.skipif(not SCENES.is_dir(), reason="U3D_REFERENCE_SCENES is not set to the SDK's TestScenes")
@pytest.mark.parametrize("name", sorted(SDK_LOADED))
def test_sdk_base_mesh_files_decode(name):
    f = u3d.decode((SCENES / name).read_bytes())
    got = {k: (m.counts["faces"], m.counts["positions"], m.counts["normals"], m.counts["texcoords"],
               len(m.declaration.shadings)) for k, m in f.meshes.items()}
    assert got == SDK_LOADED[name]
    for mesh in f.meshes.values():
        assert mesh.faces.min() >= 0 and mesh.faces.max() < mesh.counts["positions"]
        assert (mesh.base.shading < len(mesh.declaration.shadings)).all()


@pytest.mark.shared_data
@pytest.mark.skipif(not (SHARED / "ankylosaurus").is_dir(), reason="../shared/data is absent")
def test_shared_coloured_scan_round_trips():
    trimesh = pytest.importorskip("trimesh")
    scan = trimesh.load(SHARED / "ankylosaurus" / "ankylosaurus_mesh.ply", process=False)
    mesh = u3d.Mesh(np.asarray(scan.vertices, np.float32), np.asarray(scan.faces),
                    np.asarray(scan.vertex_normals, np.float32), np.asarray(scan.visual.vertex_colors, np.uint8))
    scene = u3d.Scene((u3d.Model("ankylosaurus", mesh, "s"),), (u3d.Shader("s", "m", vertex_colors=True),),
                      (u3d.Material("m"),))
    got = u3d.decode(u3d.encode(scene)).mesh_of("ankylosaurus")
    assert got.counts["faces"] == 69636 and got.counts["positions"] == 34820
    assert np.array_equal(got.faces, mesh.faces) and np.array_equal(got.colors, mesh.colors)


def _dump(path):
    return subprocess.run([sys.executable, "-m", "u3d", "dump", str(path)], capture_output=True, text=True)


def test_dump_command_lists_blocks_and_fields(tmp_path, scene):
    path = tmp_path / "scene.u3d"
    path.write_bytes(u3d.encode(scene))
    run = _dump(path)
    assert run.returncode == 0, run.stderr
    out = run.stdout
    assert out.startswith("@0 FileHeader\n")
    assert "  ModelNode\n    name = 'head'" in out
    assert "BaseMesh" in out and "corner_positions = int64[" in out
    assert "MetaEntry(key='description', value='Ünïcode – text', attributes=0)" in out


def test_dump_command_reports_a_bad_file(tmp_path):
    path = tmp_path / "bad.u3d"
    path.write_bytes(b"\x55\x33\x44\x00" + b"\xff" * 10)
    run = _dump(path)
    assert run.returncode == 2
    assert "u3d: error:" in run.stderr and "at byte 0" in run.stderr


def _coloured_progressive_grid(k: int) -> tuple[u3d.Mesh, bytes]:
    mesh = grid_mesh(k, normals=False, colors=True)
    scene = u3d.Scene((u3d.Model("grid", mesh, "s"),), (u3d.Shader("s", "m", vertex_colors=True),),
                      (u3d.Material("m"),))
    return mesh, u3d.encode(scene, progressive=u3d.Progressive(0.01))


def test_dump_ends_with_what_the_file_decodes_to(tmp_path):
    mesh, data = _coloured_progressive_grid(12)
    path = tmp_path / "grid.u3d"
    path.write_bytes(data)
    run = _dump(path)
    assert run.returncode == 0, run.stderr
    summary = run.stdout.split("decoded:\n", 1)[1]
    assert summary.startswith(f"  mesh 'grid': {mesh.n_positions} positions, {mesh.n_faces} faces, 0 normals,"
                              f" {mesh.n_positions} diffuse colours, 0 texcoords resolution ")
    assert summary.rstrip().endswith(f"..{mesh.n_positions}")


def test_dump_refuses_an_empty_file_and_a_damaged_progressive_stream(tmp_path):
    empty = tmp_path / "empty.u3d"
    empty.write_bytes(b"")
    run = _dump(empty)
    assert run.returncode == 2 and "does not start with a file header" in run.stderr
    _, encoded = _coloured_progressive_grid(30)
    data = bytearray(encoded)
    (at,) = [o for r, o in read_blocks(encoded) if isinstance(r, ProgressiveMesh)]
    data[at + 40: at + 72] = b"\xff" * 32  # inside the coded updates, the block framing intact
    damaged = tmp_path / "damaged.u3d"
    damaged.write_bytes(bytes(data))
    run = _dump(damaged)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "(progressive mesh 'grid'): update " in run.stderr
    assert "ProgressiveMesh" in run.stdout and "decoded:" not in run.stdout


def test_truncated_file_is_refused_with_the_offset(scene):
    data = u3d.encode(scene)
    with pytest.raises(u3d.DecodeError, match="runs past the end"):
        u3d.decode(data[:-40])
    with pytest.raises(u3d.DecodeError, match="file size field says"):
        u3d.decode(data + bytes(12))
