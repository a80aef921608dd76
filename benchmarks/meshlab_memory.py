"""Bytes per face MeshLab holds: a mesh loaded into a MeshSet, and the peak while it decimates it.

The figures behind ``publisher/stages/slabs.py``'s slab size: a wavy height field of about ``--faces``
faces (numpy), loaded through ``publisher.meshlab.meshset`` (resident memory before and after), then
quadric edge collapse to 75 % of its faces (the process's peak resident memory above the numpy arrays).

Usage: python benchmarks/meshlab_memory.py [--faces 2000000]
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)

from publisher.meshlab import meshset  # noqa: E402
from publisher.model import Mesh  # noqa: E402


def resident() -> int:
    """This process's resident bytes now."""
    return int(Path("/proc/self/statm").read_text().split()[1]) * resource.getpagesize()


def height_field(faces: int) -> Mesh:
    n = int(np.sqrt(faces / 2)) + 1
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    vertices = np.stack([u.ravel(), v.ravel(), 0.01 * np.sin(20 * u.ravel()) * np.cos(13 * v.ravel())], 1)
    index = np.arange(n * n).reshape(n, n)
    a, b, c, d = index[:-1, :-1].ravel(), index[1:, :-1].ravel(), index[:-1, 1:].ravel(), index[1:, 1:].ravel()
    tris = np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)]).astype(np.int32)
    return Mesh(vertices=vertices, faces=tris, colors=np.full((n * n, 4), 128, np.uint8))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--faces", type=int, default=2_000_000)
    args = parser.parse_args()
    mesh = height_field(args.faces)
    before = resident()
    ms = meshset(mesh)
    loaded = resident() - before
    start = time.perf_counter()
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(0.75 * mesh.n_faces), qualitythr=0.3,
                                                optimalplacement=True, autoclean=True)
    seconds = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - before
    print(f"{mesh.n_faces:,} faces: loaded {loaded / mesh.n_faces:.0f} B/face; decimating to 75 % "
          f"({seconds:.1f} s) peak {peak / mesh.n_faces:.0f} B/face above the numpy arrays")


if __name__ == "__main__":
    main()
