"""u3d encoder against pymeshlab's U3D export: speed, and Flate-compressed size.

    .venv/bin/python benchmarks/u3d.py [--quick] [--textured | --layout [--levels DIR]]

Meshes: a synthetic 400k-face height field with normals and colours, and the shared scans in
../shared/data (read here with trimesh, not with publisher's ingest). pymeshlab runs in a child
process per save (every second save in one process fails) with the en_US.UTF-8 locale it needs,
generated with localedef into a temporary LOCPATH. Sizes are zlib level 6, as a PDF Flate stream.

Variants of our file: "default" (what encode writes), "snap" (positions rounded to the largest
power of two not above pymeshlab's position step, so equal or finer precision; normals to 10
fractional bits), "snap+order" (also vertices renumbered in first-use order), "snap-normals"
(also no normals, as pymeshlab writes), "plain" (snap in the no-compression profile), "pieces"
(snap cut into spatially compact models of < 0x3FFF vertices under a group by
u3d.pieces.split_compact, so every index is coded in a static context at log2(count) bits instead
of a plain U32), "pieces-normals" (the same without normals), "progressive" (no normals, positions
on pymeshlab's own step, one model), "prog-p2" (on the power-of-two step), "prog-pieces"
(progressive, cut the same way: each split position is then coded in the static context of the
resolution at log2(k) bits, which past 0x3FFE positions is a plain U32). "prog f/s" times
"progressive" (one mesh, so one thread), "pieces f/s" "prog-pieces" (cutting included; the pieces
are coded on every core, see u3d.encode's threads).

Textured meshes (``--textured`` for only these): the shared scans with UVs (per corner, no
normals, no texture image: only mesh bytes), as a base mesh (snapped to the same power-of-two
step) and progressive (positions on that step, UVs on u3d.Progressive's default uv_step, 2^-14,
and on 2^-13), one model and cut into pieces as the PDF builder does; speeds of the base mesh
and of the pieces, next to pymeshlab's save of the same mesh without UVs.

Block layouts (``--layout`` for only this table): every mesh progressive (no normals; colours or
UVs where the scan has them), on the PDF builder's "auto" step (the diagonal / 2^14 rounded down to
a power of two), as one model and cut into pieces as the PDF builder does, in u3d.encode's two
layouts: "single" (a base mesh of one root per component, one block per mesh, no priority
updates: the encoder before the "sdk" layout) and "sdk" (the default: what the reference SDK's
writer writes). Raw and zlib level 6 bytes, encode speed (best of 3), the number of progressive
blocks, and whether our reader decodes the "sdk" file to the counts written. Meshes: the
synthetic one, the shared scans and, with ``--levels DIR``, the *.ply levels of a built demo
(its lods/ folder; each level one mesh, vertex colours, no segments). Then the block sequence of
pymeshlab's file (the SDK's own writer) and of ours for the same meshes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[0] = str(ROOT)  # not benchmarks/: its html.py and u3d.py would shadow the modules of that name

import u3d  # noqa: E402
from u3d import layout  # noqa: E402
from u3d.blocks import read_blocks  # noqa: E402
from u3d.pieces import split_compact  # noqa: E402
from u3d.records import BaseMesh, MeshDeclaration, ModifierChain, PriorityUpdate, ProgressiveMesh  # noqa: E402

SHARED = ROOT.parent / "shared" / "data"

_PYMESHLAB_CHILD = r"""
import json, os, sys, time
import numpy as np, pymeshlab
a = np.load(sys.argv[1])
kw = dict(vertex_matrix=a["positions"].astype(np.float64), face_matrix=a["faces"].astype(np.int32))
if "normals" in a: kw["v_normals_matrix"] = a["normals"].astype(np.float64)
if "colors" in a: kw["v_color_matrix"] = a["colors"].astype(np.float64) / 255.0
ms = pymeshlab.MeshSet(); ms.set_verbosity(False); ms.add_mesh(pymeshlab.Mesh(**kw))
t = time.perf_counter(); ms.save_current_mesh(sys.argv[2], save_vertex_color="colors" in a)
dt = time.perf_counter() - t
print("RESULT " + json.dumps({"seconds": dt}))
"""


def grid(k: int = 449) -> tuple[str, dict]:
    xs, ys = np.meshgrid(np.arange(k + 1, dtype=np.float64), np.arange(k + 1, dtype=np.float64))
    z = 3.0 * np.sin(xs / 17.0) * np.cos(ys / 23.0)
    pos = (np.c_[xs.ravel(), ys.ravel(), z.ravel()] * 0.01).astype(np.float32)
    i = np.arange(k * (k + 1)).reshape(k, k + 1)[:, :k].ravel()
    faces = np.r_[np.c_[i, i + 1, i + k + 1], np.c_[i + 1, i + k + 2, i + k + 1]]
    import trimesh

    nrm = np.asarray(trimesh.Trimesh(pos, faces, process=False).vertex_normals, np.float32)
    rng = np.random.default_rng(0)
    base = np.c_[128 + 100 * np.sin(xs.ravel() / 31), 128 + 90 * np.cos(ys.ravel() / 29), 120 + 0 * xs.ravel()]
    col = np.clip(base + rng.normal(0, 6, base.shape), 0, 255).astype(np.uint8)
    return "synthetic 400k", dict(positions=pos, faces=faces, normals=nrm,
                                  colors=np.c_[col, np.full(len(col), 255, np.uint8)])


def scan(name: str, path: Path) -> tuple[str, dict]:
    import trimesh

    m = trimesh.load(path, process=False, force="mesh")
    arrays = dict(positions=np.asarray(m.vertices - m.vertices.mean(axis=0), np.float32), faces=np.asarray(m.faces),
                  normals=np.asarray(m.vertex_normals, np.float32))
    colors = getattr(m.visual, "vertex_colors", None) if m.visual.kind == "vertex" else None
    if colors is not None:
        arrays["colors"] = np.asarray(colors, np.uint8)
    return name, arrays


def meshes(quick: bool):
    name, a = grid(200 if quick else 449)
    yield name, a
    yield name + " (geometry)", dict(positions=a["positions"], faces=a["faces"])
    for name, rel in [("ankylosaurus", "ankylosaurus/ankylosaurus_mesh.ply"),
                      ("nefertiti", "nefertiti/nefertiti-lowres.obj"),
                      ("demosthenes", "demosthenes/demosthenes-low-res.obj"),
                      ("bali_mask (geometry)", "bali_mask/mask-gltf-2.0_separated-valid.gltf")]:
        if (SHARED / rel).exists():
            yield scan(name, SHARED / rel)


def encode_arrays(a: dict, mesh_fn=lambda m: m, *, normals=True, **kw) -> tuple[bytes, u3d.Mesh]:
    mesh = mesh_fn(u3d.Mesh(a["positions"], a["faces"], a.get("normals") if normals else None, a.get("colors")))
    scene = u3d.Scene((u3d.Model("scan", mesh, "s"),), (u3d.Shader("s", "m", vertex_colors="colors" in a),),
                      (u3d.Material("m"),))
    return u3d.encode(scene, **kw), mesh


def encode_pieces(a: dict, mesh_fn, *, normals=True, **kw) -> bytes:
    """The mesh cut into models of at most 0x3FFE vertices under one group (static indices; and,
    progressive, split positions in static contexts)."""
    mesh = mesh_fn(u3d.Mesh(a["positions"], a["faces"], a.get("normals") if normals else None, a.get("colors")))
    pieces = split_compact(mesh) if mesh.n_positions > 0x3FFE else [mesh]  # as the PDF builder does
    models = tuple(u3d.Model(f"scan-{i}", piece, "s", parent="scan") for i, piece in enumerate(pieces))
    scene = u3d.Scene((u3d.Group("scan"),) + models, (u3d.Shader("s", "m", vertex_colors="colors" in a),),
                      (u3d.Material("m"),))
    return u3d.encode(scene, **kw)


def textured_meshes():
    import trimesh

    for name, rel in [("bali_mask (textured)", "bali_mask/mask-gltf-2.0_separated-valid.gltf")]:
        if not (SHARED / rel).exists():
            continue
        m = trimesh.load(SHARED / rel, process=False, force="mesh")
        faces = np.asarray(m.faces, np.int64)
        yield name, u3d.Mesh(np.asarray(m.vertices - m.vertices.mean(axis=0), np.float32), faces,
                             uvs=np.asarray(m.visual.uv, np.float32)[faces])


def textured_rows(tmp: Path, env: dict) -> None:
    print(f"{'textured mesh':22} {'faces':>7} {'step':>9} | {'base f/s':>9} {'pieces f/s':>10} {'pml s':>6}"
          f" {'vs pml':>7} | {'base':>9} {'prog 2^-14':>11} {'pieces':>9} {'prog 2^-13':>11} {'ratio':>6}")
    for name, mesh in textured_meshes():
        print(textured_row(name, mesh, tmp, env))
    print("f/s: faces per second, the base mesh (snapped to the step) and 'pieces' (progressive, UVs on 2^-14, cut into"
          " models of < 0x3FFF vertices as the PDF builder does, on every core); 'pml s' is pymeshlab's save of the"
          " same mesh without UVs (a lower bound on a textured save); sizes: zlib level 6 bytes of the whole U3D file"
          " (no texture image); ratio: base / pieces\n")


def textured_row(name: str, mesh: u3d.Mesh, tmp: Path, env: dict) -> str:
    """One line of the textured table: ``mesh`` encoded as the base mesh, progressive and in pieces."""
    m = len(mesh.faces)
    diag = float(np.linalg.norm(mesh.positions.max(axis=0) - mesh.positions.min(axis=0)))
    step = 2.0 ** np.floor(np.log2(diag / 2**14))  # the PDF's position_step auto
    scene = lambda mm: u3d.Scene((u3d.Model("scan", mm, "s"),), (u3d.Shader("s", "m"),), (u3d.Material("m"),))  # noqa: E731
    base = lambda: u3d.encode(scene(layout.snap_positions(mesh, step)))  # noqa: E731
    prog = lambda uv_step: u3d.encode(scene(mesh), progressive=u3d.Progressive(step, uv_step))  # noqa: E731
    pieces = lambda: encode_pieces(dict(positions=mesh.positions, faces=mesh.faces), lambda _: mesh,  # noqa: E731
                                   normals=False, progressive=u3d.Progressive(step))
    base_s, pieces_s = best_time(base), best_time(pieces)
    pml = pymeshlab_save(dict(positions=mesh.positions, faces=mesh.faces), tmp, env)  # its geometry-only save
    ps = f"{pml['seconds']:6.2f} {pml['seconds'] / pieces_s:6.0f}x" if pml else f"{'-':>6} {'-':>7}"
    sizes = [len(zlib.compress(d, 6)) for d in (base(), prog(2.0**-14), pieces(), prog(2.0**-13))]
    return (f"{name:22} {m:7d} {step:9.2e} | {m / base_s:9.0f} {m / pieces_s:10.0f} {ps} |"
            f" {sizes[0]:9d} {sizes[1]:11d} {sizes[2]:9d} {sizes[3]:11d} {sizes[0] / sizes[2]:5.2f}x")

def best_time(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def locale_env(tmp: Path) -> dict:
    loc = tmp / "locale"
    if not (loc / "en_US.UTF-8").exists():
        loc.mkdir(exist_ok=True)
        subprocess.run(["localedef", "-i", "en_US", "-f", "UTF-8", str(loc / "en_US.UTF-8")], check=False,
                       capture_output=True)
    return dict(os.environ, LOCPATH=str(loc), LANG="en_US.UTF-8", LC_ALL="en_US.UTF-8")


def pymeshlab_save(a: dict, tmp: Path, env: dict) -> dict | None:
    npz, out = tmp / "mesh.npz", tmp / "pymeshlab.u3d"
    out.unlink(missing_ok=True)
    np.savez(npz, **a)
    run = subprocess.run([sys.executable, "-c", _PYMESHLAB_CHILD, str(npz), str(out)], env=env,
                         capture_output=True, text=True)
    line = [ln for ln in run.stdout.splitlines() if ln.startswith("RESULT ")]
    if not line or not out.exists():
        return None
    data = out.read_bytes()
    decl = next(b for r, _ in read_blocks(data) if isinstance(r, ModifierChain) for b in r.blocks
                if isinstance(b, MeshDeclaration))
    return dict(json.loads(line[0][7:]), raw=len(data), flate=len(zlib.compress(data, 6)), step=decl.position_iq,
                normals=decl.normal_count, colors=decl.diffuse_count)


def measure(name: str, a: dict, tmp: Path, env: dict) -> tuple:
    """One row of the main table: ``a`` encoded in every variant, timed, and saved by pymeshlab."""
    m = len(a["faces"])
    data, _ = encode_arrays(a)
    seconds = best_time(lambda: encode_arrays(a))
    pml = pymeshlab_save(a, tmp, env)
    step = layout.power_of_two_step(pml["step"]) if pml else 2.0 ** -12
    snap = lambda mesh: layout.snap_normals(layout.snap_positions(mesh, step))  # noqa: E731
    pstep = pml["step"] if pml else step
    prog = lambda s: encode_arrays(a, normals=False, progressive=u3d.Progressive(s))[0]  # noqa: E731
    prog_pieces = lambda: encode_pieces(a, lambda mesh: mesh, normals=False,  # noqa: E731
                                        progressive=u3d.Progressive(pstep))
    prog_seconds = best_time(lambda: prog(pstep))
    pieces_seconds = best_time(prog_pieces)
    variants = {
        "default": data,
        "snap": encode_arrays(a, snap)[0],
        "snap+order": encode_arrays(a, lambda mesh: layout.first_use_order(snap(mesh)))[0],
        "snap-normals": encode_arrays(a, snap, normals=False)[0],
        "plain": encode_arrays(a, snap, no_compression=True)[0],
        "pieces": encode_pieces(a, snap),
        "pieces-normals": encode_pieces(a, snap, normals=False),
        "progressive": prog(pstep),
        "prog-p2": prog(step),
        "prog-pieces": prog_pieces(),
    }
    sizes = {k: len(zlib.compress(v, 6)) for k, v in variants.items()}
    return name, m, seconds, pml, step, len(data), sizes, prog_seconds, pieces_seconds

def auto_step(positions: np.ndarray) -> float:
    """The PDF builder's position_step "auto": the diagonal / 2^14, rounded down to a power of two."""
    p = np.asarray(positions, np.float64)
    return float(2.0 ** np.floor(np.log2(np.linalg.norm(p.max(axis=0) - p.min(axis=0)) / 2**14)))


def layout_meshes(quick: bool, levels: Path | None):
    """(name, u3d.Mesh without normals) for the layout table."""
    import trimesh

    name, a = grid(200 if quick else 449)
    yield name, u3d.Mesh(a["positions"], a["faces"], colors=a["colors"])
    for name, rel in [("ankylosaurus", "ankylosaurus/ankylosaurus_mesh.ply"),
                      ("nefertiti", "nefertiti/nefertiti-lowres.obj"),
                      ("demosthenes", "demosthenes/demosthenes-low-res.obj")]:
        if (SHARED / rel).exists():
            _, a = scan(name, SHARED / rel)
            yield name, u3d.Mesh(a["positions"], a["faces"], colors=a.get("colors"))
    yield from textured_meshes()
    for path in sorted(levels.glob("*.ply")) if levels else ():
        m = trimesh.load(path, process=False, force="mesh")
        colors = np.asarray(m.visual.vertex_colors, np.uint8) if m.visual.kind == "vertex" else None
        yield f"demo {path.stem}", u3d.Mesh(np.asarray(m.vertices, np.float32), np.asarray(m.faces), colors=colors)


def _layout_scene(mesh: u3d.Mesh, pieces: bool) -> u3d.Scene:
    parts = split_compact(mesh) if pieces and mesh.n_positions > 0x3FFE else [mesh]
    if pieces:
        nodes = (u3d.Group("scan"),) + tuple(u3d.Model(f"scan-{i}", p, "s", parent="scan") for i, p in enumerate(parts))
    else:
        nodes = (u3d.Model("scan", mesh, "s"),)
    return u3d.Scene(nodes, (u3d.Shader("s", "m", vertex_colors=mesh.colors is not None),), (u3d.Material("m"),))


def _decodes(data: bytes, scene: u3d.Scene) -> bool:
    """Our reader decodes every model to the position and face counts written."""
    f = u3d.decode(data)
    return all(f.mesh_of(m.name).counts["positions"] == m.mesh.n_positions
               and f.mesh_of(m.name).counts["faces"] == m.mesh.n_faces
               for m in scene.nodes if isinstance(m, u3d.Model))


def layout_rows(quick: bool, levels: Path | None) -> None:
    head = (f"{'mesh':22} {'vertices':>8} {'faces':>7} {'models':>6} | {'single raw':>10} {'sdk raw':>10} {'raw':>7}"
            f" | {'single fl6':>10} {'sdk fl6':>10} {'fl6':>7} | {'single f/s':>10} {'sdk f/s':>10} | {'blocks':>6}"
            f" {'decoded':>7}")
    print(head)
    for name, mesh in layout_meshes(quick, levels):
        prog = u3d.Progressive(auto_step(mesh.positions))
        for pieces in (False, True):
            scene = _layout_scene(mesh, pieces)
            models = sum(isinstance(n, u3d.Model) for n in scene.nodes)
            if pieces and models == 1:
                continue  # small enough to be one piece: the same as one model
            out = {}
            for which in ("single", "sdk"):
                run = lambda scene=scene, prog=prog, which=which: u3d.encode(scene, progressive=prog, layout=which)  # noqa: E731
                data = run()
                out[which] = (len(data), len(zlib.compress(data, 6)), mesh.n_faces / best_time(run), data)
            (r1, f1, s1, _), (r2, f2, s2, sdk) = out["single"], out["sdk"]
            blocks = sum(isinstance(r, ProgressiveMesh) for r, _ in read_blocks(sdk))
            label = f"{name} ({'pieces' if pieces else 'one'})"
            print(f"{label:22} {mesh.n_positions:8d} {mesh.n_faces:7d} {models:6d} | {r1:10d} {r2:10d}"
                  f" {100 * (r2 - r1) / r1:+6.2f}% | {f1:10d} {f2:10d} {100 * (f2 - f1) / f1:+6.2f}% |"
                  f" {s1:10.0f} {s2:10.0f} | {blocks:6d} {'yes' if _decodes(sdk, scene) else 'NO':>7}")
    print("raw / fl6: bytes of the whole U3D file, as written and after zlib level 6 (the PDF's Flate stream);"
          " the % columns: sdk against single; f/s: faces encoded per second (best of 3, pieces on every core);"
          " blocks: progressive continuation blocks in the sdk file; decoded: our reader gives every model's counts\n")


def _sequence(data: bytes) -> str:
    """The top-level blocks, one short word each: P<priority>, chain[...], base <positions>,
    PM <updates>, or the block's kind."""
    words = []
    for rec, _ in read_blocks(data):
        if isinstance(rec, PriorityUpdate):
            words.append(f"P{rec.priority}")
        elif isinstance(rec, ProgressiveMesh):
            start, end = rec.start_resolution, rec.end_resolution
            words.append(f"PM {start}..{end} ({end - start})")
        elif isinstance(rec, BaseMesh):
            words.append(f"base {len(rec.positions)}")
        elif isinstance(rec, ModifierChain):
            inner = [f"decl {b.min_resolution}..{b.max_resolution}" if isinstance(b, MeshDeclaration)
                     else type(b).__name__ for b in rec.blocks]
            words.append(f"chain[{', '.join(inner)}]")
        else:
            words.append(type(rec).__name__)
    return ", ".join(words)


def sequence_rows(quick: bool, tmp: Path, env: dict) -> None:
    """pymeshlab's file and ours (the sdk layout, one model, geometry only) for the same meshes."""
    name, a = grid(100)
    meshes = [(f"{name.split()[0]} 10k", dict(positions=a["positions"], faces=a["faces"]))]
    if (SHARED / "demosthenes/demosthenes-low-res.obj").exists():
        _, d = scan("demosthenes", SHARED / "demosthenes/demosthenes-low-res.obj")
        meshes.append(("demosthenes", dict(positions=d["positions"], faces=d["faces"])))
    for name, a in meshes:
        pml = pymeshlab_save(a, tmp, env)
        theirs = (tmp / "pymeshlab.u3d").read_bytes() if pml else None
        mesh = u3d.Mesh(a["positions"], a["faces"])
        ours = u3d.encode(_layout_scene(mesh, False), progressive=u3d.Progressive(pml["step"] if pml else 1e-3))
        print(f"{name}, {mesh.n_positions} vertices, {mesh.n_faces} faces")
        print(f"  pymeshlab: {_sequence(theirs) if theirs else 'failed'}")
        print(f"  ours:      {_sequence(ours)}")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a 80k-face synthetic mesh instead of 400k")
    parser.add_argument("--textured", action="store_true", help="only the textured meshes' table")
    parser.add_argument("--layout", action="store_true", help="only the block layouts' tables")
    parser.add_argument("--levels", type=Path, help="a built demo's lods/ folder: its *.ply levels in the layout table")
    args = parser.parse_args()
    encode_arrays(grid(8)[1])  # compile the kernels outside the timings
    encode_arrays(grid(8)[1], normals=False, progressive=u3d.Progressive(0.01))
    tmp = Path(tempfile.mkdtemp(prefix="u3d-bench-"))
    env = locale_env(tmp)
    if args.layout:
        layout_rows(args.quick, args.levels)
        sequence_rows(args.quick, tmp, env)
        return
    textured_rows(tmp, env)
    if args.textured:
        return
    rows = [measure(name, a, tmp, env) for name, a in meshes(args.quick)]
    print(f"{'mesh':26} {'faces':>7} {'u3d s':>7} {'faces/s':>10} {'pml s':>7} {'speed-up':>8} | "
          f"{'pml step':>9} {'our step':>9} | {'prog s':>7} {'prog f/s':>9} {'pieces f/s':>10} {'vs pml':>7} | "
          f"{'pml flate':>9} (n,c) | " + " ".join(f"{k:>12}" for k in rows[0][6]))
    for name, m, seconds, pml, step, _raw, sizes, prog_seconds, pieces_seconds in rows:
        ps = f"{pml['seconds']:7.2f} {pml['seconds'] / seconds:7.0f}x" if pml else f"{'failed':>7} {'-':>8}"
        pf = f"{pml['flate']:9d} ({pml['normals']},{pml['colors']})" if pml else f"{'-':>9} (-,-)"
        pv = f"{pml['seconds'] / pieces_seconds:6.0f}x" if pml else f"{'-':>7}"
        ratio = lambda s, pml=pml: f"{s:>7d} {s / pml['flate']:.2f}x" if pml else f"{s:>12d}"  # noqa: E731
        print(f"{name:26} {m:7d} {seconds:7.3f} {m / seconds:10.0f} {ps} | "
              f"{pml['step'] if pml else 0:9.2e} {step:9.2e} | "
              f"{prog_seconds:7.3f} {m / prog_seconds:9.0f} {m / pieces_seconds:10.0f} {pv} | {pf} | "
              + " ".join(ratio(s) for s in sizes.values()))
    print("\nsizes: zlib level 6 bytes, and the ratio to pymeshlab's; (n,c) = normal and colour counts in"
          " pymeshlab's file; pml step = its position inverse quantisation (quality 500);\n'speed-up' is the"
          " default base mesh's, 'vs pml' prog-pieces' (what the PDF builder writes) against pymeshlab's save")


if __name__ == "__main__":
    main()
