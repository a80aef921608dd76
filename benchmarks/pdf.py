"""Our 3D PDF against MeshLab's U3D route, per scan: sizes, what costs most, build time per engine.

    .venv/bin/python benchmarks/pdf.py [--quick] [--no-meshlab] [--no-variants]

For each shared scan in ../shared/data and the generated sample column, the level compared is the
scan's own surface (point clouds: screened Poisson at depth 8), cut into three segments by height
(the scans carry none). Columns:

- ``ply``: binary PLY of that level (what publisher writes under lods/), the unit of every ratio;
- ``ours``: the PDF written by the native engine (colours or texture and segments kept), and its U3D
  stream alone after Flate;
- ``meshlab``: pymeshlab's U3D export of the same mesh with vertex colours (one mesh, no segments,
  progressive encoding, normals dropped; a child process per save with the en_US.UTF-8 locale it
  needs), embedded in the same document by the same engine;
- ``vs ml``: our PDF divided by MeshLab's (target <= 0.7); the paper's open-source route reached 12 %
  of the PLY only by dropping colour and segments;
- the cost table: our U3D's Flate bytes by part (positions, normals, colours, face indices of base
  meshes; "progressive": positions and connectivity of progressive meshes, one coded stream; texture;
  the rest: node, resource and shader blocks);
- build time per engine (native, latex with lualatex and with pdflatex), whole builder;
- layout variants of the U3D stream, Flate bytes (see ``VARIANTS``).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# this folder holds html.py and u3d.py, which would shadow the standard library's html and our u3d package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(ROOT))

import u3d  # noqa: E402
from publisher.builders.pdf import build_pdf  # noqa: E402
from publisher.builders.pdf.finish import finish_pdf  # noqa: E402
from publisher.builders.pdf.latex import tex_program  # noqa: E402
from publisher.builders.pdf.model3d import build_model3d  # noqa: E402
from publisher.builders.pdf.native import build_native  # noqa: E402
from publisher.config import PdfSettings, project_from_dict  # noqa: E402
from publisher.ingest import read_scan, write_ply  # noqa: E402
from publisher.model import Deviation, Lod, Mesh, Segment  # noqa: E402
from publisher.pipeline import surface_of  # noqa: E402
from publisher.publication import Publication  # noqa: E402
from publisher.report import DeviationRow  # noqa: E402
from publisher.views import standard_views  # noqa: E402
from u3d.build import mesh_records  # noqa: E402
from u3d.meshblocks import write_base_mesh  # noqa: E402
from u3d.records import BaseMesh, ProgressiveMesh  # noqa: E402

SHARED = ROOT.parent / "shared" / "data"
SCANS = [("ankylosaurus", "ankylosaurus/ankylosaurus_mesh.ply", "z"),
         ("nefertiti", "nefertiti/nefertiti-lowres.obj", "y"),
         ("demosthenes", "demosthenes/demosthenes-low-res.obj", "y"),
         ("bali_mask", "bali_mask/mask-gltf-2.0_separated-valid.gltf", "y"),
         ("church (cloud)", "church_pointcloud/pc.ply", "z")]

VARIANTS = {
    "default": {},
    "base mesh": {"mesh_encoding": "base"},
    "no split": {"split_models": False},
    "pieces 1024": {"piece_vertices": 1024},
    "pieces 16382": {"piece_vertices": 16382},
    "normals": {"normals": True},
    "8-bit colour": {"colour_bits": 8},
    "5-bit colour": {"colour_bits": 5},
    "float32 pos": {"position_step": "off"},
    "as u3d 1.0": {"split_models": False, "normals": True, "colour_bits": 8, "position_step": "off"},
}

_PYMESHLAB_CHILD = r"""
import sys, numpy as np, pymeshlab
a = np.load(sys.argv[1])
kw = dict(vertex_matrix=a["positions"], face_matrix=a["faces"].astype(np.int32))
if "colors" in a: kw["v_color_matrix"] = a["colors"] / 255.0
ms = pymeshlab.MeshSet(); ms.set_verbosity(False); ms.add_mesh(pymeshlab.Mesh(**kw))
ms.save_current_mesh(sys.argv[2], save_vertex_color="colors" in a)
"""


def locale_env(tmp: Path) -> dict:
    loc = tmp / "locale"
    if not (loc / "en_US.UTF-8").exists():
        loc.mkdir(exist_ok=True)
        subprocess.run(["localedef", "-i", "en_US", "-f", "UTF-8", str(loc / "en_US.UTF-8")], capture_output=True)
    return dict(os.environ, LOCPATH=str(loc), LANG="en_US.UTF-8", LC_ALL="en_US.UTF-8")


def meshlab_u3d(mesh: Mesh, tmp: Path, env: dict) -> bytes | None:
    """pymeshlab's U3D of ``mesh`` with vertex colours (sampled from the texture when textured)."""
    arrays = {"positions": mesh.vertices.astype(np.float64), "faces": mesh.faces}
    colours = vertex_colours(mesh)
    if colours is not None:
        arrays["colors"] = colours.astype(np.float64)
    npz, out = tmp / "mesh.npz", tmp / "meshlab.u3d"
    out.unlink(missing_ok=True)
    np.savez(npz, **arrays)
    subprocess.run([sys.executable, "-c", _PYMESHLAB_CHILD, str(npz), str(out)], env=env, capture_output=True,
                   timeout=600)
    return out.read_bytes() if out.exists() else None


def vertex_colours(mesh: Mesh) -> np.ndarray | None:
    """(n, 4) uint8: the mesh's vertex colours, or its texture sampled at each vertex's first corner."""
    if mesh.colors is not None:
        return np.asarray(mesh.colors)
    if mesh.texture is None or mesh.uvs is None:
        return None
    image = mesh.texture.image
    h, w = image.shape[:2]
    uv = np.zeros((mesh.n_vertices, 2), np.float32)
    uv[mesh.faces.ravel()] = mesh.uvs.reshape(-1, 2)
    x = np.clip((uv[:, 0] * w).astype(int), 0, w - 1)
    y = np.clip(((1 - uv[:, 1]) * h).astype(int), 0, h - 1)
    rgb = image[y, x, :3]
    return np.concatenate([rgb, np.full((len(rgb), 1), 255, np.uint8)], axis=1)


def height_segments(mesh: Mesh, up_axis: str) -> tuple[Mesh, tuple[Segment, ...]]:
    """Three segments by height (lower, middle, upper third of the faces' centroids)."""
    k = "xyz".index(up_axis[-1])
    z = mesh.vertices[mesh.faces, k].mean(axis=1)
    cuts = np.quantile(z, [1 / 3, 2 / 3])
    labels = np.searchsorted(cuts, z).astype(np.int32)
    segments = tuple(Segment(code=i, id=s, name=s.capitalize(), colour=c) for i, (s, c) in
                     enumerate((("lower", (200, 90, 60)), ("middle", (90, 160, 80)), ("upper", (70, 100, 200)))))
    return mesh.with_(labels=labels), segments


def load(name: str, rel: str, up: str, quick: bool) -> Mesh | None:
    project = project_from_dict({"object": {"title": name, "identifier": "bench", "licence": "CC-BY-4.0"},
                                 "inputs": [{"path": "x.ply"}],
                                 "reconstruct": {"depth": 7 if quick else 8, "threads": 1}},
                                source=Path("bench.toml"))
    if rel == "sample column":
        from publisher.synthetic import fluted_column

        cloud = fluted_column(40_000 if quick else 120_000)
        from publisher.model import Scan

        scan = Scan(cloud, np.zeros(3), (), "synthetic")
    else:
        if not (SHARED / rel).exists():
            return None
        scan = read_scan(SHARED / rel)
    mesh = surface_of(scan, project)[0]
    return mesh


def publication_of(name: str, mesh: Mesh, up: str, pdf: dict) -> Publication:
    mesh, segments = height_segments(mesh, up)
    project = project_from_dict({"object": {"title": name, "identifier": "bench", "licence": "CC-BY-4.0",
                                            "institution": "benchmark"},
                                 "inputs": [{"path": "x.ply"}], "pdf": pdf}, source=Path("bench.toml"))
    dev = Deviation(0, 0, 0, 0, mesh.diagonal(), mesh.n_vertices)
    lod = Lod("full", mesh, "original", {}, dev)
    ply = len(write_ply(mesh, texture_file="full.png" if mesh.texture is not None else None))
    row = DeviationRow("full", "original", mesh.n_faces, mesh.n_vertices, ply, 0, 0, 0, 0, 0, 0, 0, 0,
                       mesh.texture is not None)
    return Publication(project, np.zeros(3), segments, standard_views(mesh, up), (lod,), (row,))


def cost_by_part(data: bytes, scene_models) -> dict[str, int]:
    """Flate bytes of each part of our U3D: every category's bytes compressed together. A progressive
    mesh interleaves positions and connectivity in one arithmetic-coded stream: its base mesh and
    progressive blocks count as "progressive"."""
    parts: dict[str, list[bytes]] = {k: [] for k in ("positions", "normals", "colours", "indices", "texture",
                                                     "progressive")}
    f = u3d.decode(data)
    progressive = {name for name, mesh in f.meshes.items() if mesh.progressive}
    offsets = [offset for _, offset in f.blocks] + [len(data)]
    for (record, start), end in zip(f.blocks, offsets[1:]):
        if isinstance(record, (BaseMesh, ProgressiveMesh)) and record.name in progressive:
            parts["progressive"].append(data[start:end])
    for model in scene_models:
        if model.name in progressive:
            continue
        _, base = mesh_records(model)
        block = write_base_mesh(base, False)
        head = 4 + len(base.name.encode()) + 4 + 24
        floats = sum(a.nbytes for a in (base.positions, base.normals, base.diffuse, base.specular, base.texcoords))
        parts["positions"].append(base.positions.tobytes())
        parts["normals"].append(base.normals.tobytes())
        parts["colours"].append(base.diffuse.tobytes())
        parts["texture"].append(base.texcoords.tobytes())  # texture coordinates, with the image below
        parts["indices"].append(block[head + floats:])
    parts["texture"] += [img for t in f.textures.values() for img in t.images]
    out = {k: len(zlib.compress(b"".join(v), 6)) if any(v) else 0 for k, v in parts.items()}
    out["other"] = max(len(zlib.compress(data, 6)) - sum(out.values()), 0)
    return out


def scene_models(pub: Publication):
    """The u3d.Model records our builder writes for ``pub`` (re-made for the cost table)."""
    from publisher.builders.pdf import model3d

    captured = []
    real = u3d.encode

    def spy(scene, **kw):
        captured.extend(scene.models)
        return real(scene, **kw)

    model3d.u3d.encode = spy
    try:
        build_model3d(pub.lods[0], pub.segments, pub.project.pdf)
    finally:
        model3d.u3d.encode = real
    return captured


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def kb(n) -> str:
    return f"{n / 1000:8.0f}" if n is not None else f"{'-':>8}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sample column and Poisson depth 7")
    parser.add_argument("--no-meshlab", action="store_true")
    parser.add_argument("--no-variants", action="store_true")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="pdf-bench-"))
    env = locale_env(tmp)
    programs = [p for p in ("lualatex", "pdflatex") if tex_program(p) == p]
    rows, costs, times, variants = [], [], [], []
    for name, rel, up in SCANS + [("sample column", "sample column", "z")]:
        mesh = load(name, rel, up, args.quick)
        if mesh is None:
            print(f"{name}: not available, skipped", file=sys.stderr)
            continue
        pub = publication_of(name, mesh, up, {})
        ply = pub.deviation[0].ply_bytes
        native, t_native = timed(lambda pub=pub: build_pdf(pub, "native"))
        doc = native.document
        ours_u3d = doc.model.flate_size
        tex_times = {}
        for program in programs:
            p2 = publication_of(name, mesh, up, {"tex_engine": program})
            _, tex_times[program] = timed(lambda p2=p2: build_pdf(p2, "latex"))
        ml_pdf = ml_u3d = None
        if not args.no_meshlab:
            data = meshlab_u3d(pub.lods[0].mesh, tmp, env)
            if data is not None:
                ml_u3d = len(zlib.compress(data, 6))
                ml_doc = dataclasses.replace(doc, model=dataclasses.replace(doc.model, data=data))
                ml_pdf = len(finish_pdf(build_native(ml_doc), ml_doc, pub.project.pdf))
        colour = "texture" if doc.model.textured else ("vertex" if doc.model.colour_bits else "none")
        rows.append((name, mesh.n_faces, mesh.n_vertices, colour, ply, len(native.data), ours_u3d, ml_pdf, ml_u3d))
        costs.append((name, cost_by_part(doc.model.data, scene_models(pub))))
        times.append((name, t_native, tex_times))
        if not args.no_variants:
            sizes = {}
            for label, change in VARIANTS.items():
                settings = PdfSettings(**change)
                sizes[label] = build_model3d(pub.lods[0], pub.segments, settings).flate_size
            if doc.model.textured:
                sizes["vertex colour"] = build_model3d(pub.lods[0], pub.segments, PdfSettings(texture=False)).flate_size
            variants.append((name, sizes))

    print(f"\n{'scan':16} {'faces':>7} {'verts':>7} {'colour':>7} | {'ply kB':>8} | {'ours PDF':>8} {'/ply':>6} "
          f"{'u3d':>8} {'/ply':>6} | {'ml PDF':>8} {'/ply':>6} {'ml u3d':>8} | {'vs ml':>6}")
    for name, m, n, colour, ply, ours, ours_u3d, ml_pdf, ml_u3d in rows:
        r = lambda x, ply=ply: f"{x / ply:6.2f}" if x else f"{'-':>6}"  # noqa: E731
        vs = f"{ours / ml_pdf:6.2f}" if ml_pdf else f"{'-':>6}"
        print(f"{name:16} {m:7d} {n:7d} {colour:>7} | {kb(ply)} | {kb(ours)} {r(ours)} {kb(ours_u3d)} {r(ours_u3d)} | "
              f"{kb(ml_pdf)} {r(ml_pdf)} {kb(ml_u3d)} | {vs}")
    print("\nour U3D by part (Flate kB; share of the stream):")
    keys = ("positions", "normals", "colours", "indices", "progressive", "texture", "other")
    print(f"{'scan':16} " + " ".join(f"{k:>15}" for k in keys))
    for name, c in costs:
        total = sum(c.values()) or 1
        print(f"{name:16} " + " ".join(f"{c[k] / 1000:8.0f} ({100 * c[k] / total:3.0f}%)" for k in keys))
    print("\nbuild time of the whole pdf builder (s):")
    print(f"{'scan':16} {'native':>8} " + " ".join(f"{p:>9}" for p in programs))
    for name, t, tex in times:
        print(f"{name:16} {t:8.2f} " + " ".join(f"{tex[p]:9.2f}" for p in programs))
    if variants:
        labels = list(dict.fromkeys(k for _, s in variants for k in s))
        print("\nU3D stream, Flate kB, by layout (default: progressive where possible, no normals, 2^-14 diagonal grid,"
              " 6-bit colour, sub-models of <= 4096 vertices):")
        print(f"{'scan':16} " + " ".join(f"{k:>13}" for k in labels))
        for name, s in variants:
            print(f"{name:16} " + " ".join(f"{s[k] / 1000:13.0f}" if k in s else f"{'-':>13}" for k in labels))


if __name__ == "__main__":
    main()
