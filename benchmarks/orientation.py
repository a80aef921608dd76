"""The up-axis estimate's hit rate: every shared scan and the sample column in the 24 axis-aligned
rotations (proper rotations: signed permutation matrices of determinant +1).

    .venv/bin/python benchmarks/orientation.py     (SHARED_DATA=DIR: the shared scans' folder)

Each rotated copy is estimated as ``publisher build`` with ``up_axis = "auto"`` would see it, with the
scan's own format as the hint (so the format's convention is wrong in 20 of the 24 rotations, as it is for
a file written the other way round). A hit is the axis used being the rotated true up axis (a fallback to
the convention counts when it happens to be right); "confident wrong" is a wrong axis given above the
confidence threshold, with no fallback and no warning. The last column is what the format's convention
alone (the starter's guess before the estimate) gets right.

The true up axes are those of benchmarks/deliverables.py SCANS, except the church: its cloud's ground
and tower stand along +Y (its SCANS entry says z, which lays the church on its side).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(ROOT))

from publisher.ingest import read_scan
from publisher.model import Mesh
from publisher.orientation import AXES, CONFIDENT, axis_rotations, estimate_up_axis, format_convention
from publisher.synthetic import fluted_column

SHARED = Path(os.environ.get("SHARED_DATA", ROOT.parent / "shared" / "data"))
"""The shared scans (``SHARED_DATA=/path/to/shared/data`` for a checkout elsewhere)."""
# name, scan, true up axis, format hint
SCANS = [
    ("ankylosaurus", "ankylosaurus/ankylosaurus_mesh.ply", "z"),
    ("nefertiti", "nefertiti/nefertiti-lowres.obj", "y"),
    ("demosthenes", "demosthenes/demosthenes-low-res.obj", "y"),
    ("bali_mask", "bali_mask/mask-gltf-2.0_separated-valid.gltf", "y"),
    ("church (cloud)", "church_pointcloud/pc.ply", "y"),
]


def rotate(mesh: Mesh, r: np.ndarray) -> Mesh:
    """``mesh`` turned by ``r`` (vertices and normals; a proper rotation keeps the winding)."""
    normals = None if mesh.normals is None else mesh.normals @ r.T
    return Mesh(vertices=mesh.vertices @ r.T, faces=mesh.faces, normals=normals)


def rotated_axis(axis: str, r: np.ndarray) -> str:
    """The signed axis ``axis`` becomes under ``r``."""
    i = AXES.index(axis)
    d = np.concatenate([np.eye(3), -np.eye(3)])[i] @ r.T
    k = int(np.argmax(np.abs(d)))
    return AXES[k if d[k] > 0 else k + 3]


def score(name: str, mesh: Mesh, up: str, format_hint: str) -> dict:
    """Estimate every rotation of ``mesh``: the row of the table."""
    hits = fallbacks = wrong_sure = convention = 0
    confidences, seconds, misses = [], [], []
    for r in axis_rotations():
        truth = rotated_axis(up, r)
        turned = rotate(mesh, r)
        start = time.process_time()
        estimate = estimate_up_axis(turned, format_hint)
        seconds.append(time.process_time() - start)
        confidences.append(estimate.confidence)
        hits += estimate.axis == truth
        convention += format_convention(format_hint) == truth
        fallbacks += estimate.fallback
        if estimate.axis != truth:
            misses.append(f"{truth}->{estimate.axis}{'' if estimate.fallback else '!'}")
            wrong_sure += not estimate.fallback
    return {"scan": name, "up": up, "hits": hits, "fallbacks": fallbacks, "confident_wrong": wrong_sure,
            "convention": convention, "confidence": float(np.median(confidences)),
            "ms": 1000 * float(np.median(seconds)), "misses": misses}


def small_tilts(name: str, mesh: Mesh, up: str, format_hint: str, degrees: float, n: int = 12) -> str:
    """Hits, fallbacks and confident wrong answers over ``n`` random turns of ``degrees`` about random
    axes (seeded): off-axis scans, which the 24 rotations do not cover."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(20)
    hits = fallbacks = wrong = 0
    for _ in range(n):
        axis = rng.normal(size=3)
        r = Rotation.from_rotvec(axis / np.linalg.norm(axis) * np.radians(degrees)).as_matrix()
        estimate = estimate_up_axis(rotate(mesh, r), format_hint)
        hits += estimate.axis == up
        fallbacks += estimate.fallback
        wrong += estimate.axis != up and not estimate.fallback
    return f"{hits} / {fallbacks} / {wrong}"


def million_faces() -> Mesh:
    """An open tube of about a million faces (a 708 x 708 grid rolled up), for the timing."""
    n = 708
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, 3, n))
    vertices = np.stack([np.cos(u).ravel(), np.sin(u).ravel(), v.ravel()], 1)
    i = np.arange(n * n).reshape(n, n)
    a, b, c, d = i[:-1, :-1].ravel(), i[:-1, 1:].ravel(), i[1:, :-1].ravel(), i[1:, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.int32)
    return Mesh(vertices=vertices, faces=faces)


def main() -> None:
    rows, tilts = [], []
    for name, path, up in SCANS:
        file = SHARED / path
        if not file.exists():
            print(f"{name}: {file} is absent, skipped", file=sys.stderr)
            continue
        scan = read_scan(file)
        rows.append(score(name, scan.mesh, up, scan.format))
        tilts.append((name, scan.mesh, up, scan.format))
    rows.append(score("sample column (cloud)", fluted_column(), "z", "ply"))
    tilts.append(("sample column (cloud)", fluted_column(), "z", "ply"))
    header = ("scan", "true up", "hits / 24", "fallbacks", "confident wrong", "median confidence", "CPU ms",
              "format convention alone")
    table = [header] + [(r["scan"], r["up"], f"{r['hits']}", f"{r['fallbacks']}", f"{r['confident_wrong']}",
                         f"{r['confidence']:.2f}", f"{r['ms']:.0f}", f"{r['convention']}") for r in rows]
    cases = 24 * len(rows)

    def share(key: str) -> str:
        total = sum(r[key] for r in rows)
        return f"{total} / {cases} ({100 * total / cases:.1f} %)"

    table.append(("all", "", share("hits"), f"{sum(r['fallbacks'] for r in rows)}",
                  f"{sum(r['confident_wrong'] for r in rows)}", "", "", share("convention")))
    widths = [max(len(row[i]) for row in table) for i in range(len(header))]
    print(f"Up-axis estimate, 24 rotations per scan (confidence threshold {CONFIDENT})\n")
    print("| " + " | ".join(c.ljust(w) for c, w in zip(header, widths)) + " |")
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for row in table[1:]:
        print("| " + " | ".join(c.ljust(w) for c, w in zip(row, widths)) + " |")
    big = million_faces()
    start = time.process_time()
    estimate_up_axis(big, "ply")
    print(f"\nA mesh of {big.n_faces:,} faces: {1000 * (time.process_time() - start):.0f} ms of CPU")
    print("\nOff-axis: 12 random turns of 10 and of 20 degrees each; hits / fallbacks / confident wrong\n")
    print("| scan | 10 degrees | 20 degrees |\n|---|---|---|")
    for name, mesh, up, fmt in tilts:
        print(f"| {name} | {small_tilts(name, mesh, up, fmt, 10)} | {small_tilts(name, mesh, up, fmt, 20)} |")
    for r in rows:
        if r["misses"]:
            print(f"\n{r['scan']} misses (true->used, ! = confident): {', '.join(r['misses'])}")


if __name__ == "__main__":
    main()
