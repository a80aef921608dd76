"""sha1 of the reference U3D encodes of the shared scans, to show a refactor of u3d/ writes the same bytes.

    .venv/bin/python benchmarks/u3d_bytes.py                  # print name, sha1, bytes, seconds
    .venv/bin/python benchmarks/u3d_bytes.py --save FILE      # also store the sha1s as JSON
    .venv/bin/python benchmarks/u3d_bytes.py --check FILE     # compare with stored sha1s (exit 1 on a change)

The seven encodes: the ankylosaurus (publisher's ingest) as a base mesh, progressive as one model
and progressive cut into pieces as the PDF builder does; the bali mask progressive with its UVs,
and with UVs and vertex colours made from its positions; nefertiti progressive and as a base mesh.
Positions are snapped to the PDF's automatic step (the diagonal / 2^14, a power of two). The
shared data is not in the repository (scans that are absent are skipped); tests/u3d/test_u3d_bytes.py
holds the same check over synthetic meshes with stored sha1s.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[0] = str(ROOT)  # not benchmarks/: its u3d.py would shadow the package

import u3d  # noqa: E402
from u3d import layout  # noqa: E402
from u3d.pieces import split_compact  # noqa: E402

SHARED = ROOT.parent / "shared" / "data"


def _scene(models, *, colours=False, group=None) -> u3d.Scene:
    nodes = ((u3d.Group(group),) if group else ()) + tuple(models)
    return u3d.Scene(nodes, (u3d.Shader("s", "m", vertex_colors=colours),), (u3d.Material("m"),))


def _step(positions: np.ndarray) -> float:
    diag = float(np.linalg.norm(positions.max(axis=0) - positions.min(axis=0)))
    return layout.power_of_two_step(max(diag, 1e-30) / 2**14)


def _ankylosaurus(data: Path):
    from publisher.ingest import read_scan

    path = data / "ankylosaurus" / "ankylosaurus_mesh.ply"
    if not path.exists():
        return
    m = read_scan(path).mesh
    colors = None if m.colors is None else np.asarray(m.colors, np.uint8)
    mesh = u3d.Mesh(np.asarray(m.vertices, np.float32), np.asarray(m.faces, np.int64), colors=colors)
    step = _step(mesh.positions)
    snapped = layout.snap_positions(mesh, step)
    c = colors is not None
    yield "ankylosaurus base", lambda: u3d.encode(_scene([u3d.Model("scan", snapped, "s")], colours=c))
    prog = u3d.Progressive(step)
    yield "ankylosaurus progressive", lambda: u3d.encode(_scene([u3d.Model("scan", snapped, "s")], colours=c),
                                                         progressive=prog)

    def pieces():
        parts = split_compact(snapped, 0x3FFE)
        models = [u3d.Model(f"scan-{i}", p, "s", parent="scan") for i, p in enumerate(parts)]
        return u3d.encode(_scene(models, colours=c, group="scan"), progressive=prog)
    yield "ankylosaurus pieces", pieces


def _bali(data: Path):
    import trimesh

    path = data / "bali_mask" / "mask-gltf-2.0_separated-valid.gltf"
    if not path.exists():
        return
    m = trimesh.load(path, process=False, force="mesh")
    faces = np.asarray(m.faces, np.int64)
    pos = np.asarray(m.vertices - m.vertices.mean(axis=0), np.float32)
    uvs = np.asarray(m.visual.uv, np.float32)[faces]
    step = _step(pos)
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    rgb = np.rint((pos - lo) / np.maximum(hi - lo, 1e-30) * 255).astype(np.uint8)
    colours = np.c_[rgb, np.full(len(rgb), 255, np.uint8)]
    textured = u3d.Mesh(pos, faces, uvs=uvs)
    both = u3d.Mesh(pos, faces, colors=colours, uvs=uvs)
    prog = u3d.Progressive(step)
    yield "bali uvs progressive", lambda: u3d.encode(_scene([u3d.Model("scan", textured, "s")]),
                                                     progressive=prog)
    yield "bali uvs+colours progressive", lambda: u3d.encode(
        _scene([u3d.Model("scan", both, "s")], colours=True), progressive=prog)


def _nefertiti(data: Path):
    from publisher.ingest import read_scan

    path = data / "nefertiti" / "nefertiti-lowres.obj"
    if not path.exists():
        return
    m = read_scan(path).mesh
    mesh = u3d.Mesh(np.asarray(m.vertices, np.float32), np.asarray(m.faces, np.int64))
    step = _step(mesh.positions)
    snapped = layout.snap_positions(mesh, step)
    yield "nefertiti progressive", lambda: u3d.encode(_scene([u3d.Model("scan", snapped, "s")]),
                                                      progressive=u3d.Progressive(step))
    yield "nefertiti base", lambda: u3d.encode(_scene([u3d.Model("scan", snapped, "s")]))


def encodes(data: Path = SHARED):
    """(name, function returning the file's bytes) for every reference encode whose scan is in ``data``."""
    yield from _ankylosaurus(data)
    yield from _bali(data)
    yield from _nefertiti(data)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--save", type=Path, help="write the sha1s to this JSON file")
    parser.add_argument("--check", type=Path, help="compare with the sha1s in this JSON file")
    parser.add_argument("--data", type=Path, default=SHARED, help="the shared scans (../shared/data)")
    args = parser.parse_args()
    stored = json.loads(args.check.read_text()) if args.check else {}
    got, changed = {}, []
    print(f"{'encode':30} {'sha1':40} {'bytes':>9} {'s':>7}  check")
    for name, fn in encodes(args.data):
        t = time.perf_counter()
        data = fn()
        dt = time.perf_counter() - t
        got[name] = hashlib.sha1(data).hexdigest()
        verdict = "" if name not in stored else ("same" if stored[name] == got[name] else "CHANGED")
        if verdict == "CHANGED":
            changed.append(name)
        print(f"{name:30} {got[name]} {len(data):9d} {dt:7.2f}  {verdict}", flush=True)
    if args.save:
        args.save.write_text(json.dumps(got, indent=1) + "\n")
    missing = sorted(set(stored) - set(got))
    if missing:
        print("not encoded here:", ", ".join(missing))
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
