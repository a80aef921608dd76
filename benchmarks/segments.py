"""Segmentation: what each automatic method finds on the shared scans, the time of segmentation and of
crack-free levels, and the price of keeping borders: deviation at equal face count of crack-free
segment levels against plain decimation of the whole mesh (target: at most 10 % more).

Usage: python benchmarks/segments.py [--threads T]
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

from publisher.config import AutoSegmentationSettings as AutoSegmentation  # noqa: E402
from publisher.config import LodLevel, project_from_dict
from publisher.config import LodSettings as Lods
from publisher.config import ReconstructionSettings as Reconstruction
from publisher.ingest import read_scan  # noqa: E402
from publisher.segmentation.assign import segment_model  # noqa: E402
from publisher.segmentation.borders import border_vertices  # noqa: E402
from publisher.segmentation.propose import propose  # noqa: E402
from publisher.stages.lods import decimate, make_lods  # noqa: E402
from publisher.stages.qa import DeviationTarget  # noqa: E402
from publisher.stages.reconstruct import reconstruct  # noqa: E402
from publisher.synthetic import fluted_column  # noqa: E402

RATIOS = (0.25, 0.10, 0.01)


def surfaces(threads: int, wanted: set[str] = frozenset()):
    """(name, full surface, up axis) for the sample column and the shared scans."""
    if not wanted or "column" in wanted:
        column, _ = reconstruct(fluted_column(), Reconstruction(depth=10, threads=threads))
        yield "column", column, "z"
    scans = [("church", "church_pointcloud/pc.ply", True, 9, "y"),
             ("ankylosaurus", "ankylosaurus/ankylosaurus_mesh.ply", False, 0, "z"),
             ("bali_mask", "bali_mask/mask-gltf-2.0_separated-valid.gltf", False, 0, "y"),
             ("nefertiti", "nefertiti/nefertiti-lowres.obj", False, 0, "y")]
    for name, rel, cloud, depth, up in scans:
        if not (DATA / rel).exists() or (wanted and name not in wanted):
            continue
        mesh = read_scan(DATA / rel).mesh
        if cloud:
            mesh, _ = reconstruct(mesh, Reconstruction(depth=depth, threads=threads))
        yield name, mesh, up


def methods_table(rows):
    print("\n## What each automatic method finds")
    print(f"{'scan':<13} {'method':<11} {'time s':>7} {'parts':>6} {'largest %':>10} {'rest %':>7}  first parts")
    for name, mesh, up in rows:
        for method in ("planes", "regions", "components"):
            start = time.perf_counter()
            proposal = propose(mesh, AutoSegmentation(), method)
            seconds = time.perf_counter() - start
            parts = proposal.parts
            rest = sum(p.area_share for p in parts if p.description == "everything else")
            named = [p for p in parts if p.description != "everything else"]
            upv = np.eye(3)["xyz".index(up)]
            notes = []
            for p in named[:6]:
                if p.normal is not None:
                    c = abs(float(np.dot(p.normal, upv)))
                    notes.append(("floor/top" if c > 0.9 else "wall" if c < 0.2 else "slope")
                                 + f" {100 * p.area_share:.0f}%")
                else:
                    notes.append(f"{100 * p.area_share:.0f}%")
            print(f"{name:<13} {method:<11} {seconds:7.2f} {len(named):6d} "
                  f"{100 * (named[0].area_share if named else 0):10.1f} {100 * rest:7.1f}  {', '.join(notes)}")


def price_table(rows):
    print("\n## Price of crack-free segment borders: mean deviation at equal face count")
    print(f"{'scan':<13} {'segments':>8} {'level':>6} {'faces':>9} {'border v':>9} {'crack-free':>11} "
          f"{'plain':>11} {'ratio':>6} {'time s':>7} {'plain s':>7}")
    for name, mesh, _up in rows:
        if name == "column":
            bands = [{"id": "base", "name": "Base", "rule": {"kind": "band", "max": 0.3}},
                     {"id": "shaft", "name": "Shaft", "rule": {"kind": "band", "min": 0.3, "max": 2.62}},
                     {"id": "capital", "name": "Capital", "rule": {"kind": "band", "min": 2.62}}]
            project = project_from_dict({"object": {"title": "c", "identifier": "c", "licence": "CC0-1.0"},
                                         "inputs": [{"path": "x"}], "segments": bands}, source=Path("bench"))
            start = time.perf_counter()
            segmented, _ = segment_model(mesh, project, np.zeros(3))
        else:
            start = time.perf_counter()
            segmented = mesh.with_(labels=propose(mesh, AutoSegmentation(), "planes").labels)
        seg_seconds = time.perf_counter() - start
        target = DeviationTarget(segmented)
        settings = Lods(levels=tuple(LodLevel(ratio=r) for r in RATIOS), cascade=False)
        start = time.perf_counter()
        lods = make_lods(segmented, settings, exact_borders=True)
        lod_seconds = time.perf_counter() - start
        n_segments = len(np.unique(segmented.labels))
        for lod in lods[1:]:
            start = time.perf_counter()
            plain = decimate(mesh.with_(labels=None), lod.mesh.n_faces, settings)
            plain_seconds = time.perf_counter() - start
            ours, theirs = target.measure(lod.mesh), target.measure(plain)
            print(f"{name:<13} {n_segments:8d} {lod.name:>6} {lod.mesh.n_faces:9,} "
                  f"{len(border_vertices(lod.mesh)):9,} {ours.mean:11.4g} {theirs.mean:11.4g} "
                  f"{ours.mean / theirs.mean:6.2f} {lod_seconds / len(RATIOS):7.1f} {plain_seconds:7.1f}")
        print(f"{'':<13} segmentation {seg_seconds:.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--scans", default="", help="comma-separated subset (default: all)")
    args = parser.parse_args()
    wanted = set(filter(None, args.scans.split(",")))
    rows = [row for row in surfaces(args.threads, wanted) if not wanted or row[0] in wanted]
    methods_table(rows)
    price_table(rows)


if __name__ == "__main__":
    main()
