"""Reconstruction: invented surface and faces per input point.

Default: the share of the Poisson surface area farther than 2 % of the bounding-box diagonal from every
input point, at octree depth 10, with and without the trim (target: under 1 % trimmed).

``--faces``: for each cloud, the depth ``publisher init`` suggests (publisher.starter.suggest_depth), the
trimmed surface's faces per input point at that depth (or at each of ``--depths``), and the plan's
face estimate (publisher.stages.reconstruct.trial_faces: ``--trial auto``, its own choice by the cloud's
size; ``crops``, four neighbourhoods at the cloud's cell size; ``subsample``, one subsample at a shallower
depth) against the real count (target: faces per point near 2, estimate within 25 %).

Usage: python benchmarks/reconstruction.py [--depth D] [--threads T] [--data DIR]
       python benchmarks/reconstruction.py --faces [--depths 8,9] [--trial auto|crops|subsample] [--sizes N,M]
              [--threads T] [--only NAME] [--data DIR]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)  # not benchmarks/: its html.py and u3d.py would shadow the modules of that name
DATA = REPO.parent / "shared" / "data"

from publisher.config import ReconstructionSettings as Reconstruction  # noqa: E402
from publisher.ingest import read_scan  # noqa: E402
from publisher.model import Mesh  # noqa: E402
from publisher.stages.reconstruct import CROPS_FROM, ideal_depth, point_spacing, reconstruct, trial_faces  # noqa: E402,E501
from publisher.starter import suggest_depth  # noqa: E402
from publisher.synthetic import fluted_column  # noqa: E402

CLOUDS = {"ankylosaurus (vertices)": "ankylosaurus/ankylosaurus_mesh.ply", "church": "church_pointcloud/pc.ply"}


def clouds(generated: tuple[int, ...] = (240_000,), data: Path = DATA, only: str = "") -> list[tuple[str, Mesh]]:
    """The generated columns and the shared clouds present (a mesh's vertices as a cloud)."""
    out = [(f"column {n // 1000}k (generated)", fluted_column(n)) for n in generated
           if only in f"column {n // 1000}k (generated)"]
    for name, rel in CLOUDS.items():
        if (data / rel).exists() and only in name:
            m = read_scan(data / rel).mesh
            out.append((name, Mesh(m.vertices, colors=m.colors, normals=m.normals)))
    return out


def invented_surface(args) -> None:
    print(f"{'cloud':<24} {'points':>9} {'Poisson faces':>13} {'far, untrimmed':>15} {'trimmed faces':>13} "
          f"{'far, trimmed':>13} {'time s':>7}")
    for name, cloud in clouds(data=args.data):
        start = time.perf_counter()
        raw, raw_report = reconstruct(cloud, Reconstruction(depth=args.depth, threads=args.threads, trim=False))
        trimmed, report = reconstruct(cloud, Reconstruction(depth=args.depth, threads=args.threads))
        seconds = (time.perf_counter() - start) / 2
        print(f"{name:<24} {report.points:9,} {raw.n_faces:13,} {100 * raw_report.far_area_fraction:14.3f}% "
              f"{trimmed.n_faces:13,} {100 * report.far_area_fraction:12.3f}% {seconds:7.1f}")


def faces_per_point(args) -> None:
    print(f"{'cloud':<26} {'points':>9} {'log2(L/s)':>9} {'ideal':>6} {'depth':>5} {'Poisson f':>10} "
          f"{'trimmed f':>10} {'f/point':>7} {'estimate':>10} {'est. err':>8} {'time s':>7}", flush=True)
    for name, cloud in clouds(tuple(int(n) for n in args.sizes.split(",")), args.data, args.only):
        extent = float(np.ptp(cloud.vertices, axis=0).max())
        spacing = point_spacing(cloud.vertices)
        ideal = ideal_depth(extent, spacing)
        depths = args.depths or [suggest_depth(extent, spacing)]
        for depth in depths:
            start = time.perf_counter()
            surface, report = reconstruct(cloud, Reconstruction(depth=depth, threads=args.threads))
            seconds = time.perf_counter() - start
            crops_from = {"auto": CROPS_FROM, "crops": 0, "subsample": cloud.n_vertices + 1}[args.trial]
            estimate = trial_faces(cloud, Reconstruction(threads=args.threads), depth, crops_from=crops_from)
            print(f"{name:<26} {cloud.n_vertices:9,} {np.log2(extent / spacing):9.2f} {ideal:6.2f} {depth:5d} "
                  f"{report.poisson_faces:10,} {surface.n_faces:10,} {surface.n_faces / cloud.n_vertices:7.2f} "
                  f"{estimate:10,} {100 * (estimate / surface.n_faces - 1):+7.1f}% {seconds:7.1f}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--depth", type=int, default=10)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--faces", action="store_true", help="faces per point at the suggested depth")
    parser.add_argument("--depths", type=lambda s: [int(v) for v in s.split(",")], default=None)
    parser.add_argument("--only", default="", help="only the clouds whose name contains this")
    parser.add_argument("--sizes", default="60000,350000", help="with --faces: the generated columns' points")
    parser.add_argument("--trial", choices=("auto", "crops", "subsample"), default="auto",
                        help="how the face estimate is made (default: the plan's own choice)")
    parser.add_argument("--data", type=Path, default=DATA, help="the shared scans (default: ../shared/data)")
    args = parser.parse_args()
    (faces_per_point if args.faces else invented_surface)(args)


if __name__ == "__main__":
    main()
