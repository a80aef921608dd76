"""The deviation stage with the full mesh whole in MeshLab against the full mesh in slabs, side by side.

A wavy height field of ``--faces`` faces (default 6,000,000; 6 m by 3 m, waves of a few centimetres) is
the full mesh; MeshLab's quadric edge collapse makes a level of 10 % of its faces, and from that one of
1 %. Each way of measuring runs in a process of its own, so its peak memory is its own: ``whole`` (the
full mesh in one MeshSet, max_faces above its faces) and ``slabs`` (max_faces ``--max-faces``, default
publisher.stages.slabs.SLAB_FACES). For each: the seconds to load the target and to measure each level,
the peak resident memory the measurement added to the process (above the meshes it was given: the
kernel's peak is reset first), and the
level's mean, RMS and max distance to the full mesh (publisher.stages.qa.DeviationTarget).

Usage: python benchmarks/deviation_slabs.py [--faces N] [--max-faces M]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)  # not benchmarks/: its html.py and u3d.py would shadow the modules of that name

from publisher.model import Mesh  # noqa: E402

LEVELS = ("d10", "d1")


def height_field(faces: int) -> Mesh:
    """A 6 m by 3 m wavy surface of about ``faces`` faces (a regular grid, two triangles a cell)."""
    ny = int(np.sqrt(faces / 4)) + 1
    nx = 2 * ny
    x, y = np.meshgrid(np.linspace(0, 6, nx), np.linspace(0, 3, ny), indexing="ij")
    z = 0.03 * np.sin(5 * x) * np.cos(4 * y) + 0.01 * np.sin(31 * x + 17 * y) + 0.002 * np.sin(157 * x)
    i = (np.arange(nx - 1)[:, None] * ny + np.arange(ny - 1)[None, :]).ravel()
    triangles = np.concatenate([np.column_stack([i, i + ny, i + ny + 1]), np.column_stack([i, i + ny + 1, i + 1])])
    return Mesh(np.column_stack([x.ravel(), y.ravel(), z.ravel()]), triangles)


def decimated(mesh: Mesh, faces: int) -> Mesh:
    """``mesh`` reduced to ``faces`` faces by MeshLab's quadric edge collapse."""
    from publisher.meshlab import from_pymeshlab, meshset

    ms = meshset(mesh)
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=faces, optimalplacement=True, autoclean=True)
    return from_pymeshlab(ms.current_mesh(), colors=False, labels=False)


def _memory_gib(field: str) -> float:
    """``VmRSS`` (resident now) or ``VmHWM`` (peak resident) of this process, GiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 2**20
    raise RuntimeError(f"/proc/self/status has no {field}")


def _reset_peak() -> None:
    """Start the peak resident memory (VmHWM) afresh from what is resident now (Linux's clear_refs 5)."""
    Path("/proc/self/clear_refs").write_text("5")


def _load(path: Path) -> Mesh:
    data = np.load(path)
    return Mesh(vertices=data["vertices"], faces=data["faces"])


def run_one(args) -> None:
    """One way of measuring (``--kind``) of the meshes in ``--folder``, its figures printed as JSON."""
    from publisher.stages.qa import DeviationTarget

    full = _load(args.folder / "full.npz")
    levels = [_load(args.folder / f"{name}.npz") for name in LEVELS]
    _reset_peak()
    before = _memory_gib("VmRSS")
    start = time.perf_counter()
    max_faces = full.n_faces if args.kind == "whole" else args.max_faces
    target = DeviationTarget(full, max_faces=max_faces)
    row = {"kind": args.kind, "load_s": time.perf_counter() - start, "levels": []}
    for level in levels:
        start = time.perf_counter()
        d = target.measure(level)
        row["levels"].append({"seconds": time.perf_counter() - start, "mean": d.mean, "rms": d.rms,
                              "max": d.max, "samples": d.samples, "faces": level.n_faces})
    row["peak_gib"] = _memory_gib("VmHWM") - before
    print(json.dumps(row))


def compare(args) -> None:
    from publisher.stages.slabs import slabs_of

    start = time.perf_counter()
    full = height_field(args.faces)
    d10 = decimated(full, full.n_faces // 10)
    d1 = decimated(d10, full.n_faces // 100)
    print(f"meshes made in {time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
    slabs = slabs_of(full, args.max_faces)
    rows = []
    with tempfile.TemporaryDirectory(prefix="deviation-slabs-") as folder:
        for name, mesh in (("full", full), ("d10", d10), ("d1", d1)):
            np.savez(Path(folder) / f"{name}.npz", vertices=mesh.vertices, faces=mesh.faces)
        for kind in ("whole", "slabs"):
            command = [sys.executable, __file__, "--one", "--kind", kind, "--folder", folder,
                       "--max-faces", str(args.max_faces)]
            out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
            rows.append(json.loads(out.strip().splitlines()[-1]))
            print(f"  {kind}: {rows[-1]['peak_gib']:.2f} GiB", file=sys.stderr, flush=True)
    print(f"\nfull mesh {full.n_faces:,} faces, {slabs.count if slabs else 1} slabs of at most about "
          f"{args.max_faces:,} faces\n")
    print("| run | peak GiB added | load s | level | faces | samples | s | mean mm | RMS mm | max mm |")
    print("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|")
    for row in rows:
        for k, (name, level) in enumerate(zip(LEVELS, row["levels"])):
            head = f"| {row['kind']} | {row['peak_gib']:.2f} | {row['load_s']:.1f} |" if k == 0 else "| | | |"
            print(f"{head} {name} | {level['faces']:,} | {level['samples']:,} | {level['seconds']:.1f} | "
                  f"{1000 * level['mean']:.6f} | {1000 * level['rms']:.6f} | {1000 * level['max']:.6f} |")
    for name, whole, sliced in zip(LEVELS, rows[0]["levels"], rows[1]["levels"]):
        gaps = {key: abs(sliced[key] - whole[key]) / whole[key] for key in ("mean", "rms", "max")}
        print(f"\n{name}: slabs against whole, relative: " + ", ".join(f"{k} {v:.1e}" for k, v in gaps.items()))


def main() -> None:
    from publisher.stages.slabs import SLAB_FACES

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--faces", type=int, default=6_000_000)
    parser.add_argument("--max-faces", type=int, default=SLAB_FACES)
    parser.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--kind", choices=("whole", "slabs"), help=argparse.SUPPRESS)
    parser.add_argument("--folder", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    (run_one if args.one else compare)(args)


if __name__ == "__main__":
    main()
