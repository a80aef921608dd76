"""Levels of a surface reconstructed to the scan's noise, with its boundary kept always against kept
only where a level can afford it, side by side.

A dense generated column (``--points``, default 20,000,000: the 20M acceptance column) is cropped to a
cube of ``--side`` metres on its shaft (default 0.78, a quarter of its height: about 4 million
points), so that ``publisher init``'s depth for the crop gives the same Poisson cells as the whole
column's depth 11, near the 1.5 mm noise. The trim then leaves hundreds of small holes; their
boundary vertices outnumber the 1 % level's faces. The crop is reconstructed once (tiles of
``--tiles`` metres, as the whole column is tiled), then its levels are made twice from the same full
surface: ``kept`` (every boundary vertex kept at every level, as before:
publisher.stages.lods.EXACT_BORDER_SHARE set past any count) and ``default`` (the boundary simplified
at a level whose boundary vertices pass a tenth of its faces). For each level: faces
asked and made, seconds, and the mean and max distance of its samples to the full surface
(publisher.stages.qa.DeviationTarget, the full surface whole in MeshLab: in slabs, the samples of the
kept boundary's fans, far beyond the margin, are measured again and again, for over 20 minutes).

Usage: python benchmarks/boundary_levels.py [--points N] [--side S] [--tiles T]
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)  # not benchmarks/: its html.py and u3d.py would shadow the modules of that name


def cropped_column(points: int, side: float, folder: Path) -> Path:
    """The generated column of ``points`` cropped to a cube of ``side`` on its shaft, as a PLY."""
    from publisher.ingest.ply import write_ply
    from publisher.model import Mesh
    from publisher.synthetic import fluted_column

    cloud = fluted_column(points)
    v = cloud.vertices
    lo = np.array([v[:, 0].min(), -side / 2, 1.0])
    keep = np.all((v >= lo) & (v < lo + side), axis=1)
    crop = Mesh(vertices=v[keep], colors=cloud.colors[keep])
    path = folder / "crop.ply"
    path.write_bytes(write_ply(crop))
    print(f"{points:,} points cropped to a {side} m cube: {len(crop.vertices):,} points", flush=True)
    return path


def reconstructed(scan: Path, tiles: float):
    """The crop's full surface with ``publisher init``'s settings and tiles of ``tiles`` m."""
    from publisher.cli import run
    from publisher.config import load_project
    from publisher.pipeline import prepare_surface
    from publisher.progress import LineDisplay

    project_file = scan.parent / "publisher.toml"
    run(["init", str(scan), "-o", str(project_file), "--quiet"])
    text = re.sub(r'^tiles = "auto"', f"tiles = {tiles}", project_file.read_text(), flags=re.M)
    project_file.write_text(text.replace('memory = "75%"', 'memory = "100%"'))
    project = load_project(project_file)
    start = time.perf_counter()
    surface = prepare_surface(project, project_file, LineDisplay())
    print(f"reconstructed at depth {project.reconstruct.depth}: "
          f"{surface.full.n_faces:,} faces in {time.perf_counter() - start:.0f} s", flush=True)
    return surface.full, project.lods


def levels_of(full, settings, keep_always: bool) -> list[dict]:
    """Each level's faces, seconds and distances, with the boundary kept always or as the default."""
    from publisher.stages import lods as lods_stage
    from publisher.stages.qa import DeviationTarget

    share = lods_stage.EXACT_BORDER_SHARE
    lods_stage.EXACT_BORDER_SHARE = float("inf") if keep_always else share
    try:
        rows, previous = [], full
        target = DeviationTarget(full, max_faces=full.n_faces)  # whole: a broken level's far samples in one pass
        for level in sorted(settings.levels, key=lambda lv: -lods_stage.target_faces(lv, full.n_faces)):
            faces = lods_stage.target_faces(level, full.n_faces)
            start = time.perf_counter()
            kept = lods_stage.boundary_kept(previous, faces, settings.preserve_boundary)[0]
            mesh = lods_stage.decimate(previous, faces, settings, name=level.label)
            seconds = time.perf_counter() - start
            previous = mesh
            measured = target.measure(mesh)
            rows.append({"level": level.label, "asked": faces, "made": mesh.n_faces, "seconds": seconds,
                         "mean": measured.mean, "max": measured.max,
                         "simplified": not kept})
            print(f"  {'kept' if keep_always else 'default'} {level.label}: {mesh.n_faces:,} faces", flush=True)
        return rows
    finally:
        lods_stage.EXACT_BORDER_SHARE = share


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=20_000_000)
    parser.add_argument("--side", type=float, default=0.78)
    parser.add_argument("--tiles", type=float, default=0.4)
    args = parser.parse_args()
    from publisher.stages.lods import open_boundary

    with tempfile.TemporaryDirectory(prefix="boundary-levels-") as tmp:
        full, settings = reconstructed(cropped_column(args.points, args.side, Path(tmp)), args.tiles)
    boundary = int(np.count_nonzero(open_boundary(full)))
    print(f"\n## Levels of a {full.n_faces:,}-face surface with {boundary:,} boundary vertices "
          f"({boundary / full.n_faces:.2%} of its faces): boundary kept always vs the default")
    kept, default = levels_of(full, settings, True), levels_of(full, settings, False)
    print(f"{'level':<6} {'asked':>9} | {'kept: made':>10} {'s':>6} {'mean mm':>8} {'max mm':>7} | "
          f"{'default: made':>13} {'s':>6} {'mean mm':>8} {'max mm':>7} {'boundary':>9}")
    for a, b in zip(kept, default):
        print(f"{a['level']:<6} {a['asked']:>9,} | {a['made']:>10,} {a['seconds']:6.1f} {a['mean'] * 1e3:8.3f} "
              f"{a['max'] * 1e3:7.1f} | {b['made']:>13,} {b['seconds']:6.1f} {b['mean'] * 1e3:8.3f} "
              f"{b['max'] * 1e3:7.1f} {'moves' if b['simplified'] else 'kept':>9}")


if __name__ == "__main__":
    main()
