"""The offline WebGL page: size against the PLY it replaces and against gltfpack, Draco against meshopt,
and decode time in headless Chromium.

For the sample column (generated, reconstructed at depth 10) and every shared scan, in one run:
- ``page / PLY``: the single file's size divided by the binary PLY size of the largest level it carries
  (target: at most 25 %);
- ``ours`` vs ``gltfpack -cc``: the GLB of the largest level from our encoder next to gltfpack's of the
  same level (geometry only: image bytes left out, since ours is a JPEG at html.texture_quality and
  gltfpack passes the input PNG through; target: ours no larger). gltfpack defaults to 14-bit positions,
  ours to 16 bits, so gltfpack at ``-vp 16`` is shown too;
- codecs: the single file built with ``html.codec = "meshopt"`` and with ``"draco"`` (DracoPy level 10,
  the same quantisation, the page then carrying Draco's decoder), their sizes and page/PLY, and which one
  ``"auto"`` takes;
- in-page timings for both pages (performance.now() in headless Chromium, SwiftShader; median of
  ``--repeats`` page loads): unpack (raw block to bytes + gunzip) and decode (the viewer's GLB reader
  with MeshoptDecoder, or with our main-thread Draco decoder; vertex normals computed when the level
  carries none, html.normals = "computed", shown on their own too) per level, Draco's one-off decoder
  start (unpack the wasm and wrapper, instantiate), and time to first frame (target: a 400k-triangle
  level decoded in at most 50 ms).

Usage: python benchmarks/html.py [--scans column,bali_mask,...] [--depth 10] [--threads 2] [--repeats 3]
Needs the built viewer bundle (npm ci && npm run build) and node_modules/.bin/gltfpack.
"""

from __future__ import annotations

import sys
from pathlib import Path

# this file is named like the standard library's html module: keep its folder off the import path
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import argparse
import json
import subprocess
import tempfile
import time

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
sys.path.insert(0, str(REPO))

from publisher.builders.html import build_html  # noqa: E402
from publisher.builders.html.geometry import _wedges  # noqa: E402
from publisher.builders.html.models import choose_lods, encode_lod  # noqa: E402
from publisher.config import project_from_dict  # noqa: E402
from publisher.gltf_container import glb_chunks  # noqa: E402
from publisher.ingest import read_scan, write_ply  # noqa: E402
from publisher.model import Mesh  # noqa: E402
from publisher.publication import Publication, default_segments  # noqa: E402
from publisher.stages.lods import make_lods  # noqa: E402
from publisher.views import standard_views  # noqa: E402
from tests.builders.browser import ARGS, CHROMIUM  # noqa: E402

SCANS = {  # name -> (path under shared/data or None for the sample, up axis, level ratios)
    "column": (None, "z", (0.3, 0.1, 0.02)),  # depth 10: about 1.35 M faces, so d30 is about 400k
    "ankylosaurus": ("ankylosaurus/ankylosaurus_mesh.ply", "z", (0.25, 0.05)),
    "church": ("church_pointcloud/pc.ply", "z", (0.25, 0.05)),
    "bali_mask": ("bali_mask/mask-gltf-2.0_separated-valid.gltf", "y", (0.25, 0.05)),
    "nefertiti": ("nefertiti/nefertiti-lowres.obj", "y", (0.25, 0.05)),
    "demosthenes": ("demosthenes/demosthenes-low-res.obj", "y", (0.25, 0.05)),
}
GLTFPACK = REPO / "node_modules" / ".bin" / "gltfpack"
CODECS = ("meshopt", "draco")


def surface(name: str, depth: int, threads: int, work: Path) -> tuple[Mesh, Path]:
    """The full-resolution surface of a case (reconstructed when the input is a point cloud)."""
    from publisher.config import ReconstructionSettings as Reconstruction
    from publisher.stages.reconstruct import reconstruct

    path, _, _ = SCANS[name]
    if path is None:
        from publisher.synthetic import fluted_column

        source = work / "column.ply"
        source.write_bytes(write_ply(fluted_column()))
    else:
        source = DATA / path
    scan = read_scan(source)
    if scan.mesh.is_point_cloud:
        cloud = Mesh(vertices=scan.mesh.vertices, colors=scan.mesh.colors, normals=scan.mesh.normals)
        mesh, _ = reconstruct(cloud, Reconstruction(depth=depth, threads=threads))
        return mesh, source
    return scan.mesh, source


def publication_for(name: str, full: Mesh, source: Path, html: dict) -> Publication:
    _, up, ratios = SCANS[name]
    project = project_from_dict({
        "units": "m", "up_axis": up, "inputs": [{"path": str(source)}], "html": html,
        "object": {"title": name, "identifier": name, "licence": "CC-BY-4.0"},
        "lods": {"levels": [{"ratio": r} for r in ratios]}, "texture": {"enabled": False},
    }, source=Path("bench.toml"))
    lods = make_lods(full, project.lods)
    return Publication(project=project, origin=np.zeros(3), segments=default_segments(full.labels),
                       views=standard_views(full, up), lods=tuple(lods), deviation=())


def plain_glb(mesh: Mesh) -> bytes:
    """An uncompressed GLB of ``mesh`` (float positions and normals, colours or texture) for gltfpack."""
    import trimesh
    from PIL import Image

    from publisher.builders.html.geometry import vertex_normals

    normals = vertex_normals(mesh)
    if mesh.uvs is not None and mesh.texture is not None:
        src, faces, uvs = _wedges(mesh.faces, mesh.uvs)
        visual = trimesh.visual.TextureVisuals(uv=uvs, image=Image.fromarray(np.asarray(mesh.texture.image)))
        tm = trimesh.Trimesh(mesh.vertices[src], faces, vertex_normals=normals[src], visual=visual, process=False)
    else:
        colors = None if mesh.colors is None else mesh.colors
        tm = trimesh.Trimesh(mesh.vertices, mesh.faces, vertex_normals=normals, vertex_colors=colors,
                             process=False)
    return tm.export(file_type="glb")


def geometry_bytes(glb: bytes) -> int:
    """GLB size without the bytes of embedded images."""
    gltf, _ = glb_chunks(glb)
    image_views = {image["bufferView"] for image in gltf.get("images", []) if "bufferView" in image}
    return len(glb) - sum(gltf["bufferViews"][i]["byteLength"] for i in image_views)


def gltfpack(glb: bytes, work: Path, *extra: str) -> bytes:
    src, out = work / "in.glb", work / "out.glb"
    src.write_bytes(glb)
    subprocess.run([str(GLTFPACK), "-i", str(src), "-o", str(out), "-cc", "-kn", *extra], check=True,
                   capture_output=True)
    return out.read_bytes()


def page_timings(page_path: Path, levels: list[str], repeats: int) -> dict:
    """Per level the median unpack/decode ms over ``repeats`` fresh loads of the page, from the viewer's
    own performance.now() records; Draco's decoder start (readyMs of the first Draco level) and the
    first frame likewise."""
    from playwright.sync_api import sync_playwright

    runs, messages = [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS, headless=True)
        for _ in range(repeats):
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.on("console", lambda m: messages.append(f"{m.type}: {m.text}")
                    if m.type in ("error", "warning") else None)
            page.on("pageerror", lambda e: messages.append(f"page error: {e}"))
            page.goto(page_path.as_uri())
            page.wait_for_function("() => window.heritageViewer && window.heritageViewer.ready === true",
                                   timeout=300_000)
            for level in levels:
                page.select_option("#hp-lod", level)
                page.wait_for_function("(n) => window.heritageViewer.state().loaded.includes(n)", arg=level,
                                       timeout=300_000)
            runs.append(page.evaluate("() => window.heritageViewer.state().timings"))
            page.close()
        browser.close()

    def median(values):
        values = [v for v in values if v is not None]
        return float(np.median(values)) if values else None

    out = {"levels": {}, "messages": sorted(set(messages)),
           "firstFrame": median([run["firstFrame"] for run in runs])}
    for level in levels:
        records = [run["levels"][level] for run in runs]
        out["levels"][level] = {key: median([r[key] for r in records])
                                for key in ("unpackMs", "decodeMs", "normalsMs", "readyMs")}
        out["levels"][level].update(codec=records[0]["codec"], faces=records[0]["faces"],
                                    decodeAll=[r["decodeMs"] for r in records])
    # the decoder is made ready once, by the first level loaded (the smallest)
    out["startMs"] = median([max(r.get("readyMs") or 0 for r in run["levels"].values()) for run in runs])
    return out


def run_case(name: str, depth: int, threads: int, repeats: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        t0 = time.perf_counter()
        full, source = surface(name, depth, threads, work)
        publication = publication_for(name, full, source, {})
        prep = time.perf_counter() - t0
        carried = choose_lods(publication.lods, publication.project.html)
        largest = carried[0]
        pages, build_s, timings = {}, {}, {}
        for codec in (*CODECS, "auto"):
            t1 = time.perf_counter()
            files = build_html(publication_for(name, full, source, {"codec": codec}) if codec != "meshopt"
                               else publication)
            build_s[codec] = time.perf_counter() - t1
            pages[codec] = files[f"{name}.html"]
            if codec in CODECS:
                path = work / f"{name}-{codec}.html"
                path.write_bytes(pages[codec])
                timings[codec] = page_timings(path, [lod.name for lod in carried], repeats)
        ply = len(write_ply(largest.mesh))
        ours = encode_lod(largest, publication.segments, publication.project.html)
        plain = plain_glb(largest.mesh)
        packed = gltfpack(plain, work)
        packed16 = gltfpack(plain, work, "-vp", "16")
    return {
        "name": name, "prep_s": prep, "build_s": build_s,
        "levels": [(lod.name, lod.mesh.n_faces) for lod in carried],
        "largest": largest.name, "largest_faces": largest.mesh.n_faces, "ply": ply,
        "page": len(pages["meshopt"]), "pages": {codec: len(data) for codec, data in pages.items()},
        "auto": "draco" if pages["auto"] == pages["draco"] else "meshopt",
        "ours": len(ours), "ours_geom": geometry_bytes(ours),
        "gltfpack": geometry_bytes(packed), "gltfpack16": geometry_bytes(packed16), "timings": timings,
    }


def mb(n: int) -> str:
    return f"{n / 1e6:.2f}"


def print_tables(results: list[dict]) -> None:
    print("\nsize: single file against the PLY of its largest level, and against gltfpack -cc (geometry, MB)")
    print(f"{'scan':13} {'largest':>8} {'faces':>8} {'PLY':>7} {'page':>7} {'page/PLY':>8}  "
          f"{'ours':>6} {'gltfpack':>8} {'gp -vp16':>8}  levels")
    for r in results:
        levels = ", ".join(f"{n} ({f:,})" for n, f in r["levels"])
        print(f"{r['name']:13} {r['largest']:>8} {r['largest_faces']:>8,} {mb(r['ply']):>7} {mb(r['page']):>7} "
              f"{100 * r['page'] / r['ply']:>7.1f}%  {mb(r['ours_geom']):>6} {mb(r['gltfpack']):>8} "
              f"{mb(r['gltfpack16']):>8}  {levels}")
    print("\ncodec: the single file with each codec (MB; Draco's includes its decoder), page / PLY of the "
          "largest level, and what auto takes")
    print(f"{'scan':13} {'meshopt':>8} {'draco':>8} {'m/PLY':>7} {'d/PLY':>7} {'draco/m':>8}  auto")
    for r in results:
        m, d = r["pages"]["meshopt"], r["pages"]["draco"]
        print(f"{r['name']:13} {mb(m):>8} {mb(d):>8} {100 * m / r['ply']:>6.1f}% {100 * d / r['ply']:>6.1f}% "
              f"{d / m:>8.2f}  {r['auto']}")
    print("\nin-page timings (headless Chromium, SwiftShader; median ms of the page loads): unpack = text to bytes + "
          "gunzip, decode = GLB reader + normals (the normals' part of it); Draco's decoder start (wasm unpacked and"
          " instantiated) once per page")
    print(f"{'scan':13} {'level':>8} {'faces':>9} {'m unpack':>8} {'m decode':>8} {'(normals)':>9} {'d unpack':>8} "
          f"{'d decode':>8} {'d/m':>6}  {'d start':>7} {'1st frame m/d':>14}")
    for r in results:
        tm, td = r["timings"]["meshopt"], r["timings"]["draco"]
        for i, (level, faces) in enumerate(r["levels"]):
            a, b = tm["levels"][level], td["levels"][level]
            ratio = b["decodeMs"] / a["decodeMs"] if a["decodeMs"] else float("nan")
            if i == 0:
                first = "/".join("n/a" if t["firstFrame"] is None else f"{t['firstFrame']:.0f}" for t in (tm, td))
                tail = f"{td['startMs']:>7.1f} {first:>14}"
            else:
                tail = ""
            normals = "n/a" if a["normalsMs"] is None else f"{a['normalsMs']:.1f}"
            print(f"{r['name']:13} {level:>8} {faces:>9,} {a['unpackMs']:>8.1f} {a['decodeMs']:>8.1f} {normals:>9} "
                  f"{b['unpackMs']:>8.1f} {b['decodeMs']:>8.1f} {ratio:>6.1f}  {tail}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scans", default=",".join(SCANS))
    parser.add_argument("--depth", type=int, default=10, help="Poisson depth for point clouds")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3, help="page loads per codec (timings are medians)")
    parser.add_argument("--json", type=Path, help="also write the results here")
    args = parser.parse_args()
    results = []
    for name in args.scans.split(","):
        if SCANS[name][0] is not None and not (DATA / SCANS[name][0]).exists():
            print(f"skip {name}: {DATA / SCANS[name][0]} is absent", file=sys.stderr)
            continue
        print(f"{name} ...", file=sys.stderr, flush=True)
        results.append(run_case(name, args.depth, args.threads, args.repeats))
    print_tables(results)
    for r in results:
        for codec, timings in r["timings"].items():
            for message in timings["messages"]:
                print(f"{r['name']} ({codec}): browser said {message}", file=sys.stderr)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
