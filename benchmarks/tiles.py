"""Tiled against whole reconstruction of one generated column, side by side in one run.

The cloud (the sample column generator, ``--points``, default 1,000,000) is reconstructed three ways,
each in a process of its own so that its peak memory is its own: whole (``tiles = "off"``, Poisson with
``--threads`` threads), tiled in a local process pool of ``--workers`` processes, and tiled on a Dask
``LocalCluster`` of ``--workers`` worker processes of one thread. For each: wall time, peak resident
memory of the run's own process and of its largest child (the Poisson child, a pool or Dask worker),
faces, the tiles; for the tiled runs the mean and RMS distance to the whole surface (both ways, MeshLab's
Hausdorff sampling: publisher.stages.qa.deviation) and the boundary edges within one Poisson cell of a
tile plane, beside the whole surface's count there (borders of the scan crossing the planes), and the
edges of three or more faces.

Usage: python benchmarks/tiles.py [--points N] [--size S] [--depth D|auto] [--threads T] [--workers W]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)  # not benchmarks/: its html.py and u3d.py would shadow the modules of that name

from publisher.config import ReconstructionSettings as Reconstruction  # noqa: E402
from publisher.model import Mesh  # noqa: E402
from publisher.synthetic import fluted_column  # noqa: E402

KINDS = ("whole", "pool", "dask")


def _peaks() -> tuple[float, float]:
    """(this process's, its largest waited-for child's) peak resident memory, GiB."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return own / 2**20, child / 2**20


def run_one(args) -> None:
    """One reconstruction (``--kind``), its mesh saved to ``--mesh``, its figures printed as JSON."""
    from publisher.stages.reconstruct import reconstruct

    cloud = fluted_column(args.points)
    depth = args.depth if args.depth == "auto" else int(args.depth)
    start = time.perf_counter()
    if args.kind == "whole":
        surface, report = reconstruct(cloud, Reconstruction(depth=depth, threads=args.threads, tiles="off"))
    elif args.kind == "pool":
        surface, report = reconstruct(cloud, Reconstruction(depth=depth, threads=args.workers, tiles=args.size))
    else:
        import distributed

        with distributed.LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                      dashboard_address=None, silence_logs=50) as cluster:
            settings = Reconstruction(depth=depth, threads=args.workers, tiles=args.size)
            surface, report = reconstruct(cloud, settings, scheduler=cluster.scheduler_address)
    seconds = time.perf_counter() - start
    np.savez(args.mesh, vertices=surface.vertices, faces=surface.faces)
    own, child = _peaks()
    print(json.dumps({"kind": args.kind, "seconds": seconds, "own_gib": own, "child_gib": child,
                      "faces": surface.n_faces, "tiles": report.tiles, "depth": report.depth}))


def _load(path: Path) -> Mesh:
    data = np.load(path)
    return Mesh(vertices=data["vertices"], faces=data["faces"])


def compare(args) -> None:
    from publisher.inspect import topology
    from publisher.stages.qa import deviation
    from publisher.stages.tiles import POISSON_SCALE, seam_boundary_edges, tile_grid

    rows = []
    with tempfile.TemporaryDirectory(prefix="tiles-bench-") as folder:
        for kind in KINDS:
            mesh = Path(folder) / f"{kind}.npz"
            command = [sys.executable, __file__, "--one", "--kind", kind, "--mesh", str(mesh),
                       "--points", str(args.points), "--size", str(args.size), "--depth", str(args.depth),
                       "--threads", str(args.threads), "--workers", str(args.workers)]
            out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
            rows.append(json.loads(out.strip().splitlines()[-1]))
            rows[-1]["mesh"] = _load(mesh)
            print(f"  {kind}: {rows[-1]['seconds']:.1f} s", file=sys.stderr, flush=True)
    cloud = fluted_column(args.points)
    grid = tile_grid(cloud.vertices, args.size)
    cell = POISSON_SCALE * float(np.ptp(cloud.vertices, axis=0).max()) / 2 ** rows[0]["depth"]
    whole = rows[0]["mesh"]
    print(f"\n{args.points:,} points, depth {rows[0]['depth']} (cell {1000 * cell:.2f} mm), tiles of "
          f"{args.size:g} ({'x'.join(map(str, grid.counts))} grid), whole with {args.threads} threads, "
          f"tiled with {args.workers} workers\n")
    print("| run | time s | peak GiB (own) | peak GiB (largest child) | faces | tiles | mean mm | RMS mm "
          "| mean mm (whole to tiled) | boundary edges at tile planes | of them away from the whole's borders "
          "| edges of three or more faces |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    scan_border = cKDTree(whole.vertices[np.unique(_boundary(whole))])
    for row in rows:
        mesh = row["mesh"]
        if row["kind"] == "whole":
            there = back = None
        else:
            there, back = deviation(mesh, whole), deviation(whole, mesh)
        mean, rms, mean_back = ("", "", "") if there is None else \
            (f"{1000 * there.mean:.3f}", f"{1000 * there.rms:.3f}", f"{1000 * back.mean:.3f}")
        print(f"| {row['kind']} | {row['seconds']:.1f} | {row['own_gib']:.2f} | {row['child_gib']:.2f} | "
              f"{row['faces']:,} | {row['tiles']} | {mean} | {rms} | {mean_back} | "
              f"{seam_boundary_edges(mesh, grid, cell)} | {_cracks(mesh, grid, cell, scan_border)} | "
              f"{topology(mesh).non_manifold_edges} |")
    bands = sample_bands()
    print("\nSegments by the sample's own band rules (samples/column/publisher.toml): each one's share of the "
          "surface's area, %\n")
    print("| run | " + " | ".join(name for name, _, _ in bands) + " |")
    print("|---|" + "---:|" * len(bands))
    for row in rows:
        print(f"| {row['kind']} | " + " | ".join(f"{100 * share:.3f}" for share in band_shares(row["mesh"], bands))
              + " |")
    same = np.array_equal(rows[1]["mesh"].vertices, rows[2]["mesh"].vertices) and \
        np.array_equal(rows[1]["mesh"].faces, rows[2]["mesh"].faces)
    print(f"\npool and Dask surfaces identical: {same}")


def _boundary(mesh: Mesh) -> np.ndarray:
    """(k, 2) the edges of ``mesh`` used by one face."""
    edges = np.sort(np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    return unique[counts == 1]


def _cracks(mesh: Mesh, grid, cell: float, scan_border) -> int:
    """Boundary edges of ``mesh`` within a cell of a tile plane and farther than 4 cells from every border
    vertex of the whole surface (``scan_border``, its k-d tree): open seams, not borders of the scan."""
    edges = _boundary(mesh)
    near = np.zeros(len(edges), bool)
    for axis, value in grid.interior_planes():
        near |= np.all(np.abs(mesh.vertices[edges, axis] - value) <= cell, axis=1)
    distance, _ = scan_border.query(mesh.vertices[edges[near]].mean(axis=1))
    return int(np.count_nonzero(distance >= 4 * cell))


def sample_bands() -> list[tuple[str, float, float]]:
    """(id, min, max) along z of each segment of the bundled sample (its rules are all z bands)."""
    import tomllib

    project = tomllib.loads((REPO / "samples" / "column" / "publisher.toml").read_text())
    return [(s["id"], s["rule"].get("min", -np.inf), s["rule"].get("max", np.inf)) for s in project["segments"]]


def band_shares(mesh: Mesh, bands) -> list[float]:
    """Each band's share of ``mesh``'s area (faces by their centroid's z)."""
    area = mesh.face_areas()
    z = mesh.vertices[mesh.faces, 2].mean(axis=1)
    return [float(area[(z >= lo) & (z < hi)].sum() / area.sum()) for _, lo, hi in bands]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--size", type=float, default=0.8, help="tile edge length, metres (default 0.8)")
    parser.add_argument("--depth", default="auto")
    parser.add_argument("--threads", type=int, default=2, help="Poisson threads of the whole run")
    parser.add_argument("--workers", type=int, default=2, help="pool processes / Dask workers")
    parser.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--kind", choices=KINDS, help=argparse.SUPPRESS)
    parser.add_argument("--mesh", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    (run_one if args.one else compare)(args)


if __name__ == "__main__":
    main()
