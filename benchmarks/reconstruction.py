"""Invented surface: share of the Poisson surface area farther than 2 % of the bounding-box diagonal
from every input point, at octree depth 10, with and without the trim (target: under 1 % trimmed).

Usage: python benchmarks/reconstruction.py [--depth D] [--threads T]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)  # not benchmarks/: its html.py and u3d.py would shadow the modules of that name
DATA = REPO.parent / "shared" / "data"

from publisher.config import ReconstructionSettings as Reconstruction  # noqa: E402
from publisher.ingest import read_scan  # noqa: E402
from publisher.model import Mesh  # noqa: E402
from publisher.stages.reconstruct import reconstruct  # noqa: E402
from publisher.synthetic import fluted_column  # noqa: E402

CLOUDS = {"ankylosaurus (vertices)": "ankylosaurus/ankylosaurus_mesh.ply", "church": "church_pointcloud/pc.ply"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--depth", type=int, default=10)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    clouds = [("column (sample)", fluted_column())]
    for name, rel in CLOUDS.items():
        if (DATA / rel).exists():
            m = read_scan(DATA / rel).mesh
            clouds.append((name, Mesh(m.vertices, colors=m.colors, normals=m.normals)))
    print(f"{'cloud':<24} {'points':>9} {'Poisson faces':>13} {'far, untrimmed':>15} {'trimmed faces':>13} "
          f"{'far, trimmed':>13} {'time s':>7}")
    for name, cloud in clouds:
        start = time.perf_counter()
        raw, raw_report = reconstruct(cloud, Reconstruction(depth=args.depth, threads=args.threads, trim=False))
        trimmed, report = reconstruct(cloud, Reconstruction(depth=args.depth, threads=args.threads))
        seconds = (time.perf_counter() - start) / 2
        print(f"{name:<24} {report.points:9,} {raw.n_faces:13,} {100 * raw_report.far_area_fraction:14.3f}% "
              f"{trimmed.n_faces:13,} {100 * report.far_area_fraction:12.3f}% {seconds:7.1f}")


if __name__ == "__main__":
    main()
