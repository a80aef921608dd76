"""How many texels a baked level needs: colour error and bytes against texture size, per level.

For each case (a vertex-coloured and a textured shared scan) and each level (quadric, recoloured as the
build does), the level is unwrapped and baked at every size from 128 to 2048 px and measured:
- ``t/face``: texels per face (the image's texels over the level's faces), ``t/sample``: texels per
  colour sample of the source (its vertices when vertex-coloured, the texels its charts cover when
  textured);
- ``error``: mean absolute RGB difference (0-255) between the source's colour and the level's, both
  looked up at the same reference points: 200,000 points spread over the source surface (area-weighted
  random points with their interpolated vertex colour, or the source's own texel centres), each
  compared with the level's nearest colour sample (texel centres in 3D, or points spread densely over
  the level's faces with interpolated vertex colour for the ``vertex`` row);
- ``JPEG``: the texture as the page carries it (quality 85, progressive), and the level's page GLB.
The ``vertex`` row is the same level with per-vertex colour and no texture (vertex-coloured sources).

Usage: python benchmarks/texture.py [--scans ankylosaurus,bali_mask] [--ratios 0.25,0.05,0.01] [--data DIR]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
# this folder holds html.py and u3d.py, which would shadow the standard library's html and our u3d package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(REPO))

from scipy.spatial import cKDTree  # noqa: E402

from publisher.builders.html.models import encode_lod, encode_texture  # noqa: E402
from publisher.config import project_from_dict  # noqa: E402
from publisher.errors import StageError  # noqa: E402
from publisher.ingest import read_scan  # noqa: E402
from publisher.model import Mesh  # noqa: E402
from publisher.publication import default_segments  # noqa: E402
from publisher.stages.lods import make_lods  # noqa: E402
from publisher.stages.texture import rasterise, texture_mesh  # noqa: E402

SCANS = {"ankylosaurus": ("ankylosaurus/ankylosaurus_mesh.ply", "z"),
         "bali_mask": ("bali_mask/mask-gltf-2.0_separated-valid.gltf", "y")}
SIZES = (128, 256, 512, 1024, 2048)
REFERENCE_POINTS = 200_000


def surface_points(mesh: Mesh, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """``n`` area-weighted random points on ``mesh`` (k, 3) and their interpolated vertex colour (k, 3)."""
    area = mesh.face_areas()
    face = rng.choice(mesh.n_faces, size=n, p=area / area.sum())
    r1, r2 = np.sqrt(rng.random(n)), rng.random(n)
    bary = np.stack([1 - r1, r1 * (1 - r2), r1 * r2], axis=1)
    corners = mesh.faces[face]
    points = np.einsum("ki,kij->kj", bary, mesh.vertices[corners])
    colours = np.einsum("ki,kij->kj", bary, mesh.colors[corners, :3].astype(np.float64))
    return points, colours


def texel_points(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """The centres of the texels inside ``mesh``'s charts, in 3D (k, 3), and their colour (k, 3)."""
    image = np.asarray(mesh.texture.image)[..., :3]
    h, w = image.shape[:2]
    texel, face, bary = rasterise(mesh.uvs, w, h)
    points = np.einsum("ki,kij->kj", bary.astype(np.float64), mesh.vertices[mesh.faces[face]])
    return points, image.reshape(-1, 3)[texel].astype(np.float64)


def reference(source: Mesh, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, int]:
    """Reference points and colours on ``source``, and its number of colour samples."""
    if source.texture is not None and source.uvs is not None:
        points, colours = texel_points(source)
        samples = len(points)
        pick = rng.choice(len(points), size=min(REFERENCE_POINTS, len(points)), replace=False)
        return points[pick], colours[pick], samples
    points, colours = surface_points(source, REFERENCE_POINTS, rng)
    return points, colours, source.n_vertices


def error(ref_points: np.ndarray, ref_colours: np.ndarray, points: np.ndarray, colours: np.ndarray) -> float:
    _, nearest = cKDTree(points).query(ref_points, workers=2)
    return float(np.abs(colours[nearest] - ref_colours).mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scans", default=",".join(SCANS))
    parser.add_argument("--ratios", default="0.25,0.05,0.01")
    parser.add_argument("--data", type=Path, default=DATA, help="the shared scans (default ../shared/data)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    ratios = [float(r) for r in args.ratios.split(",")]
    for name in args.scans.split(","):
        rel, up = SCANS[name]
        scan = read_scan(args.data / rel)
        source = scan.mesh
        project = project_from_dict({
            "units": "m", "up_axis": up, "inputs": [{"path": str(args.data / rel)}],
            "object": {"title": name, "identifier": name, "licence": "CC-BY-4.0"},
            "lods": {"levels": [{"ratio": r} for r in ratios]}}, source=Path("bench.toml"))
        lods = make_lods(source, project.lods)[1:]
        segments = default_segments(source.labels)
        ref_points, ref_colours, samples = reference(source, rng)
        print(f"\n{name}: {source.n_faces:,} faces, {samples:,} colour samples")
        print(f"{'level':6} {'faces':>7} {'size':>6} {'t/face':>8} {'t/sample':>8} {'error':>6} "
              f"{'JPEG':>9} {'page GLB':>9}")
        for lod in lods:
            mesh = lod.mesh
            glb = encode_lod(lod, segments, project.html)
            if mesh.colors is not None and source.colors is not None:
                points, colours = surface_points(mesh, 64 * mesh.n_faces, rng)
                print(f"{lod.name:6} {mesh.n_faces:7,} {'vertex':>6} {'':>8} {'':>8} "
                      f"{error(ref_points, ref_colours, points, colours):6.1f} {'':>9} {len(glb):9,}")
            for size in SIZES:
                try:
                    baked = texture_mesh(mesh, source, size=size)
                except StageError as exc:
                    print(f"{lod.name:6} {mesh.n_faces:7,} {size:6} {size * size / mesh.n_faces:8.1f}  {exc.message}")
                    continue
                points, colours = texel_points(baked)
                jpeg = encode_texture(baked.texture, size, project.html.texture_quality).data
                glb = encode_lod(lod.__class__(lod.name, baked, lod.method, lod.parameters), segments, project.html)
                print(f"{lod.name:6} {mesh.n_faces:7,} {size:6} {size * size / mesh.n_faces:8.1f} "
                      f"{size * size / samples:8.2f} {error(ref_points, ref_colours, points, colours):6.1f} "
                      f"{len(jpeg):9,} {len(glb):9,}", flush=True)


if __name__ == "__main__":
    main()
