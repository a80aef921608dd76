"""Poisson's subsample: how many points each grid size keeps, and what it does to the surface.

    .venv/bin/python benchmarks/subsample.py [--points 240000] [--threads 2]

The sample column (noise 1.5 mm) is reconstructed with the project's defaults (the density's depth,
refinement onto every point) with the subsample grid at 1/3, 1/2 and 1 leaf cell (publisher's
CELLS_PER_LEAF 3, 2, 1). Each surface is measured against the noise-free column (the same generator with
no noise, four times the points): the mean and RMS distance from the surface's vertices to the nearest
noise-free point (a measure that includes the noise-free cloud's own spacing, the same for every row,
so compare rows, not absolute values).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)


def main() -> None:
    import numpy as np
    from scipy.spatial import cKDTree

    import publisher.stages.subsample as subsample
    from publisher.config import ReconstructionSettings
    from publisher.stages.reconstruct import reconstruct
    from publisher.synthetic import fluted_column

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=240_000)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    noisy = fluted_column(args.points)
    truth = cKDTree(fluted_column(4 * args.points, noise=0.0).vertices)
    print(f"{'cells per leaf':>14} {'depth':>5} {'Poisson points':>15} {'faces':>9} {'mean mm':>8} {'RMS mm':>7} "
          f"{'time s':>7}")
    for cells in (3, 2, 1):
        subsample.CELLS_PER_LEAF = cells
        start = time.perf_counter()
        surface, report = reconstruct(noisy, ReconstructionSettings(threads=args.threads))
        seconds = time.perf_counter() - start
        d, _ = truth.query(surface.vertices)
        print(f"{cells:>14} {report.depth:>5} {report.poisson_points:>15,} {surface.n_faces:>9,} "
              f"{1000 * d.mean():8.3f} {1000 * np.sqrt((d * d).mean()):7.3f} {seconds:7.0f}")


if __name__ == "__main__":
    main()
