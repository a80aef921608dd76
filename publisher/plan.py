"""A plan before the work: how long a build will take and how much memory it will need, on this machine.

Each stage's wall time and peak memory are linear in four figures of the work (:class:`Workload`): one,
the input points, the points screened Poisson is given, and the full-resolution faces; the coefficients
are a calibration that ``benchmarks/plan.py --calibrate`` measures on generated clouds and writes to
``publisher/calibration.json`` (with the machine it ran on). Memory is the sum over the build's
processes (the main one and a stage's child process), on top of the bytes the scan itself holds.

``publisher init`` prints the plan of the depth it suggests (and suggests a smaller one when that does
not fit); ``publisher build`` prints it after reading the scan and stops at once when the peak would pass
``[limits] memory``, saying what would fit.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import ConfigError
from .progress import human_bytes

__all__ = ["Workload", "StageEstimate", "Plan", "Calibration", "FEATURES", "load_calibration", "estimate",
           "machine_memory", "machine_cores", "cloud_workload", "mesh_workload", "check_plan",
           "CALIBRATION_FILE", "held_bytes", "plan_build", "check_reading"]

CALIBRATION_FILE = Path(__file__).with_name("calibration.json")

FEATURES = ("one", "points", "poisson_points", "faces")
"""What each stage's time and memory are linear in (see :meth:`Workload.features`)."""

@dataclass(frozen=True)
class Workload:
    """The figures a plan is made from.

    points : input points (a cloud) or vertices (a mesh); scan_bytes : what the scan's arrays hold
    poisson_points : the points screened Poisson is given (0 for a mesh)
    faces : the full-resolution surface's faces (a cloud's: estimated from a trial reconstruction)
    depth : the Poisson depth, or None for a mesh
    """

    points: int
    scan_bytes: int
    poisson_points: int
    faces: int
    depth: int | None = None
    tiled_share: float = 1.0
    """The share of the reconstruction's memory held at once when it runs in tiles (the workers' tiles
    against the whole cloud); 1.0 whole."""

    def features(self) -> np.ndarray:
        """(4,) float64: 1, points, poisson_points, faces."""
        return np.array([1.0, self.points, self.poisson_points, self.faces])


@dataclass(frozen=True)
class StageEstimate:
    """A stage's expected wall time (s) and the peak memory of the build while it runs (bytes)."""

    name: str
    seconds: float
    peak_bytes: int


@dataclass(frozen=True)
class Calibration:
    """Per stage, coefficients of :data:`FEATURES` for seconds and for memory above the scan's own bytes.

    stages : name -> (seconds coefficients (4,), bytes coefficients (4,)), in build order
    machine : where they were measured ({"cores", "memory", "date"})
    """

    stages: dict[str, tuple[tuple[float, ...], tuple[float, ...]]]
    machine: dict

    @classmethod
    def from_json(cls, data: dict) -> Calibration:
        return cls({name: (tuple(c["seconds"]), tuple(c["bytes"])) for name, c in data["stages"].items()},
                   dict(data.get("machine", {})))

    def to_json(self) -> dict:
        return {"features": list(FEATURES), "machine": self.machine,
                "stages": {name: {"seconds": list(s), "bytes": list(b)} for name, (s, b) in self.stages.items()}}


@lru_cache(maxsize=1)
def load_calibration(path: Path = CALIBRATION_FILE) -> Calibration:
    """The calibration shipped with the package."""
    return Calibration.from_json(json.loads(path.read_text(encoding="utf-8")))


def machine_memory() -> int:
    """This machine's physical memory in bytes."""
    return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def machine_cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


@dataclass(frozen=True)
class Plan:
    """The expected stages of a build, what it may use, and whether it fits."""

    workload: Workload
    stages: tuple[StageEstimate, ...]
    limit: int
    machine: int
    threads: int
    calibrated_cores: int

    @property
    def peak_bytes(self) -> int:
        return max((s.peak_bytes for s in self.stages), default=self.workload.scan_bytes)

    @property
    def seconds(self) -> float:
        return float(sum(s.seconds for s in self.stages))

    @property
    def fits(self) -> bool:
        return self.peak_bytes <= self.limit

    @property
    def peak_stage(self) -> str:
        return max(self.stages, key=lambda s: s.peak_bytes).name if self.stages else "ingest"

    def summary(self) -> str:
        """One line: the work, the expected time and peak memory, and the limit."""
        w = self.workload
        what = (f"{w.points:,} points, Poisson depth {w.depth} on {w.poisson_points:,} of them, about "
                f"{w.faces:,} faces" if w.depth is not None else f"{w.points:,} vertices, {w.faces:,} faces")
        return (f"{what}: about {_duration(self.seconds)} and {human_bytes(self.peak_bytes)} at most "
                f"(in {self.peak_stage}); this build may use {human_bytes(self.limit)}")

    def to_json(self) -> dict:
        """The workload, every stage's estimate, the peak, the total and the limit."""
        return {"workload": dict(self.workload.__dict__), "seconds": round(self.seconds, 1),
                "peak_bytes": self.peak_bytes, "limit_bytes": self.limit, "fits": self.fits,
                "stages": [{"name": s.name, "seconds": round(s.seconds, 1), "peak_bytes": s.peak_bytes}
                           for s in self.stages]}

    def lines(self) -> list[str]:
        """The summary, then one line per stage."""
        return [self.summary()] + [f"  {s.name:<12} {_duration(s.seconds):>9}  {human_bytes(s.peak_bytes):>9}"
                                   for s in self.stages]


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{max(seconds, 1):.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


TILE_OVERLAP_SHARE = 1.2
"""A tile's points with its overlap, against its core's."""

THREADED = ("reconstruct",)
"""Stages whose time divides by the threads (screened Poisson, the normals and the k-d tree queries)."""


def estimate(workload: Workload, limit: int, machine: int | None = None, threads: int | None = None,
             calibration: Calibration | None = None) -> Plan:
    """The plan of ``workload`` on this machine with ``threads`` threads (default: its cores)."""
    calibration = calibration or load_calibration()
    threads = threads or machine_cores()
    cores = int(calibration.machine.get("cores", threads))
    x = workload.features()
    stages = []
    for name, (seconds, extra) in calibration.stages.items():
        if name == "reconstruct" and workload.depth is None:
            continue
        time = float(np.dot(seconds, x))
        above = max(float(np.dot(extra, x)), 0.0)
        if name in THREADED:
            time *= cores / max(1, min(threads, machine_cores()))
            above *= workload.tiled_share
        stages.append(StageEstimate(name, max(time, 0.0), int(workload.scan_bytes + above)))
    return Plan(workload, tuple(stages), limit, machine or machine_memory(), threads, cores)


def cloud_workload(points: np.ndarray, held: int, depth: int, faces: int, tiled: float = 1.0) -> Workload:
    """The workload of reconstructing ``points`` (n, 3) float64 at ``depth`` into about ``faces`` faces;
    ``held`` the bytes the scan holds, ``tiled`` its :func:`tiled_share`. The Poisson points are counted
    exactly (:mod:`.stages.subsample`)."""
    from .stages.subsample import poisson_sample

    sample = poisson_sample(points, depth)
    return Workload(len(points), held, sample.count(len(points)), faces, depth, tiled)


def tiled_share(points: np.ndarray, size: float | None, threads: int) -> float:
    """The share of the whole reconstruction's memory that a reconstruction of ``points`` (n, 3) in tiles of
    ``size`` holds at once: the ``threads`` workers' fullest tiles, their overlaps counted, against the
    whole cloud; 1.0 for a whole reconstruction (``size`` None)."""
    if size is None:
        return 1.0
    from .stages.tiles import fullest_tile_points

    return min(1.0, threads * fullest_tile_points(points, size) * TILE_OVERLAP_SHARE / len(points))


def mesh_workload(vertices: int, faces: int, held: int) -> Workload:
    """The workload of a mesh scan (no reconstruction)."""
    return Workload(vertices, held, 0, faces, None)


def check_plan(plan: Plan, smaller: Plan | None = None, where: str = "limits.memory") -> None:
    """Raise a one-line :class:`ConfigError` when ``plan`` does not fit, naming what would fit
    (``smaller``: the plan of the largest depth that fits, or None when none does)."""
    if plan.fits:
        return
    share = f"{100 * plan.limit / plan.machine:.0f} % of this machine's {human_bytes(plan.machine)}"
    text = (f"this build needs about {human_bytes(plan.peak_bytes)} (in {plan.peak_stage}) but may use "
            f"{human_bytes(plan.limit)} ({share})")
    if smaller is not None and smaller.workload.depth is not None:
        text += (f"; Poisson depth {smaller.workload.depth} needs about {human_bytes(smaller.peak_bytes)} and "
                 f"fits: set reconstruct.depth = {smaller.workload.depth}, or raise limits.memory")
    elif plan.workload.depth is not None:
        text += "; no Poisson depth from 8 fits: raise limits.memory, or cut the cloud into tiles"
    else:
        text += "; raise limits.memory, or decimate the mesh before publishing"
    raise ConfigError(text, where=where)


def held_bytes(mesh) -> int:
    """The bytes a :class:`~publisher.model.Mesh`'s arrays hold."""
    arrays = [mesh.vertices, mesh.faces, mesh.colors, mesh.normals, mesh.uvs, mesh.labels,
              *mesh.vertex_scalars.values()]
    texture = 0 if mesh.texture is None else mesh.texture.image.nbytes + len(mesh.texture.encoded or b"")
    return int(sum(a.nbytes for a in arrays if a is not None)) + texture


def plan_build(mesh, settings, limit: int, index=None, threads: int | None = None) -> tuple[Plan, Plan | None]:
    """(the plan of building ``mesh``, and when it does not fit the plan of the largest smaller depth
    that does, or None). ``settings`` the reconstruction settings; ``index`` the cloud's
    :class:`~publisher.stages.reconstruct.CloudIndex` (None for a mesh that is not reconstructed)."""
    held = held_bytes(mesh)
    if index is None:
        return estimate(mesh_workload(mesh.n_vertices, mesh.n_faces, held), limit, threads=threads), None
    from .model import Mesh
    from .stages.reconstruct import trial_faces

    cloud = Mesh(mesh.vertices, normals=mesh.normals)
    faces = trial_faces(cloud, settings, index.depth, tree=index.tree)
    size = index.tile_size
    if size is not None:  # each tile's Poisson has its share of the subsample, the workers' fullest tiles at once
        share = tiled_share(mesh.vertices, size, threads or settings.threads)
        workload = Workload(mesh.n_vertices, held, index.sample.count(mesh.n_vertices), faces, index.depth, share)
        return estimate(workload, limit, threads=threads), None
    plan = estimate(Workload(mesh.n_vertices, held, index.sample.count(mesh.n_vertices), faces, index.depth),
                    limit, threads=threads)
    if plan.fits:
        return plan, None
    for depth in range(index.depth - 1, 7, -1):
        smaller = estimate(cloud_workload(mesh.vertices, held, depth, faces // 4 ** (index.depth - depth)),
                           limit, threads=threads)
        if smaller.fits:
            return plan, smaller
    return plan, None


def check_reading(paths, limit: int, machine: int | None = None) -> None:
    """Before any file is read: a one-line :class:`ConfigError` naming the file when the points its
    header declares cannot even be read within ``limit`` bytes, with how many would fit."""
    from .ingest.counts import HELD_PER_POINT, reading_bytes

    machine = machine or machine_memory()
    for path in paths:
        declared = reading_bytes(Path(path))
        if declared is None or declared[1] <= limit:
            continue
        points, needed = declared
        share = f"{100 * limit / machine:.0f} % of this machine's {human_bytes(machine)}"
        fits = int(limit / (needed / max(points, 1)))
        raise ConfigError(f"declares {points:,} points: reading them needs about {human_bytes(needed)}, but this "
                          f"build may use {human_bytes(limit)} ({share}); about {fits:,} points would fit "
                          f"(about {HELD_PER_POINT} bytes per point besides the file's own): raise limits.memory, "
                          "or cut the scan into tiles", path=Path(path), where="limits.memory")
