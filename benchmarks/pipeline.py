"""Per-stage wall time and peak memory of the build, next to the floor: the library calls it wraps.

For the sample column and every shared scan, in one run, each scan in its own process (so peak memory
is that scan's):
- ``ours``: the stage's wall time in the real pipeline (publisher.pipeline.build, default settings from
  ``publisher init``, the sample's own project file);
- ``calls``: the time spent inside pymeshlab filters and xatlas during that stage (measured by wrapping
  them), i.e. the floor no wrapper can go below; ``overhead`` = ours - calls (our I/O, conversions,
  bookkeeping), reported per stage and as a share of the total (target: at most 25 %);
- ``bare``: the same steps as a plain pymeshlab script (load, normals, Poisson, colour transfer,
  decimation of the full mesh to each level, Hausdorff, save PLY), for a second baseline.

``--large N`` adds a generated column of N points built with ``publisher init``'s defaults; its peak memory
is that of the build's processes together (the long filters run in child processes, whose wall time
counts as library time), and above 5M points the plain script is not run.

Usage: python benchmarks/pipeline.py [--scans column,church,...] [--large N_POINTS] [--threads T]
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)  # not benchmarks/: its html.py and u3d.py would shadow the modules of that name
DATA = REPO.parent / "shared" / "data"
SCANS = {
    "column": None,  # the bundled sample, generated
    "ankylosaurus": ("ankylosaurus/ankylosaurus_mesh.ply", True),
    "church": ("church_pointcloud/pc.ply", False),
    "bali_mask": ("bali_mask/mask-gltf-2.0_separated-valid.gltf", False),
    "nefertiti": ("nefertiti/nefertiti-lowres.obj", False),
    "demosthenes": ("demosthenes/demosthenes-low-res.obj", False),
}


# -- inside the child process -------------------------------------------------------------------

class CallClock:
    """Wraps pymeshlab filters and xatlas so the time spent inside them is summed."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.depth = 0  # pymeshlab's filter methods call apply_filter: count the outermost call only

    def wrap(self, owner, name: str) -> None:
        original = getattr(owner, name)

        @functools.wraps(original)
        def timed(*args, **kwargs):
            if self.depth:
                return original(*args, **kwargs)
            self.depth += 1
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - start
                self.depth -= 1

        setattr(owner, name, timed)

    def install(self) -> None:
        import pymeshlab
        import xatlas

        import publisher.child

        # the long filters of a large build run in child processes: the call's whole wall time counts
        self.wrap(publisher.child, "run_in_child")
        for module in ("publisher.stages.reconstruct", "publisher.stages.lods", "publisher.stages.bake"):
            mod = __import__(module, fromlist=["run_in_child"])
            mod.run_in_child = publisher.child.run_in_child
        # tiles run in pool (or Dask) workers: normals, Poisson, the trim and the clip of each tile
        import publisher.stages.tiles

        self.wrap(publisher.stages.tiles, "run_tasks")

        skip = {"set_verbosity", "current_mesh", "mesh", "add_mesh", "number_meshes", "mesh_number",
                "set_current_mesh", "current_mesh_id"}
        for name in dir(pymeshlab.MeshSet):
            if not name.startswith("_") and name not in skip and callable(getattr(pymeshlab.MeshSet, name)):
                self.wrap(pymeshlab.MeshSet, name)
        self.wrap(xatlas.Atlas, "generate")
        self.wrap(xatlas.Atlas, "add_mesh")


def project_for(name: str, folder: Path, points: int | None, threads: int) -> Path:
    """The sample's own project file for the column; ``publisher init``'s defaults for a generated
    column of ``points`` (``--large``) and for the shared scans."""
    from publisher.cli import run
    from publisher.demo import prepare_sample

    if name == "column" and not points:
        return prepare_sample(folder, 240_000)
    if name == "column":
        sample = prepare_sample(folder / "sample", points)
        project = folder / "publisher.toml"
        run(["init", str(sample.parent / "column.ply"), "-o", str(project), "--quiet"])
        return project
    relative, as_cloud = SCANS[name]
    project = folder / "publisher.toml"
    run(["init", str(DATA / relative), "-o", str(project), "--quiet"])
    if as_cloud:
        project.write_text(project.read_text().replace("points_from_mesh = false", "points_from_mesh = true"))
    return project


def child(name: str, points: int | None, threads: int, keep: str | None = None) -> dict:
    from publisher.config import load_project
    from publisher.pipeline import build
    from publisher.progress import Display, peak_rss_bytes

    clock = CallClock()
    clock.install()

    class ClockedDisplay(Display):
        """Records, per stage, the time spent inside the wrapped library calls."""

        def __init__(self):
            super().__init__()
            self.calls: dict[str, float] = {}
            self.tree_peaks: dict[str, int] = {}

        @contextmanager
        def _bar(self, stage_name, total):
            before = clock.seconds
            sampler.peak = sampler.last  # the processes' peak while this stage runs
            yield lambda: None
            self.calls[stage_name] = clock.seconds - before
            self.tree_peaks[stage_name] = max(sampler.peak, sampler.last)

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        out = Path(keep) / f"{name}-{points or 'sample'}" if keep else tmp / "out"  # --keep: to open them
        out.parent.mkdir(parents=True, exist_ok=True)
        project = load_project(project_for(name, tmp, points, threads))
        project = project.model_copy(update={"reconstruct": project.reconstruct.model_copy(
            update={"threads": threads})})
        sampler = TreeMemory()
        display = ClockedDisplay()
        start = time.perf_counter()
        with sampler:
            result = build(project, out, display)
        total = time.perf_counter() - start
        bare = {} if points and points > BARE_POINTS else bare_script(project, tmp / "bare", threads)
    peaks = display.tree_peaks
    return {"name": name, "total": total, "peak_rss": max(peak_rss_bytes(), sampler.overall),
            "stages": [{"name": t.name, "seconds": t.seconds, "calls": display.calls.get(t.name, 0.0),
                        "peak_rss": peaks.get(t.name) or t.peak_rss} for t in display.timings],
            "faces": result.levels[0].faces, "points": result.input_points, "bare": bare,
            "reconstruction": result.reconstruction}


BARE_POINTS = 5_000_000
"""Above this many points the plain pymeshlab script is not run (at 20M it needs more memory than the
build it is compared with; its floor is then the time inside the build's own library calls)."""


class TreeMemory:
    """The peak resident memory of this process and its child processes together, sampled every 0.2 s."""

    def __init__(self) -> None:
        self.peak = 0      # since the last reset (a stage's)
        self.overall = 0   # the whole run's
        self.last = 0      # the latest sample
        self._stop = False

    def _run(self) -> None:
        import psutil

        me = psutil.Process()
        while not self._stop:
            try:
                now = sum(p.memory_info().rss for p in [me, *me.children(recursive=True)])
                self.peak, self.overall, self.last = max(self.peak, now), max(self.overall, now), now
            except psutil.Error:
                pass
            time.sleep(0.2)

    def __enter__(self):
        import threading

        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop = True
        self._thread.join()


def bare_script(project, folder: Path, threads: int) -> dict:
    """The plain pymeshlab route through the same steps (what a MeshLab script would do)."""
    import pymeshlab

    from publisher.stages.lods import target_faces

    folder.mkdir()
    times: dict[str, float] = {}
    ms = pymeshlab.MeshSet()
    start = time.perf_counter()
    path = project.input_paths()[0]
    ms.load_new_mesh(str(path))
    times["ingest"] = time.perf_counter() - start
    start = time.perf_counter()
    if ms.current_mesh().face_number() == 0 or project.reconstruct.points_from_mesh:
        ms.compute_normal_for_point_clouds(k=project.reconstruct.normal_neighbours)
        ms.generate_surface_reconstruction_screened_poisson(depth=project.reconstruct.depth, preclean=True,
                                                            threads=threads)
        ms.transfer_attributes_per_vertex(sourcemesh=0, targetmesh=1, colortransfer=True)
    times["reconstruct"] = time.perf_counter() - start
    full_id = ms.current_mesh_id()
    full_faces = ms.current_mesh().face_number()
    start = time.perf_counter()
    ids = []
    for level in project.lods.levels:
        if level.method != "quadric":
            continue
        ms.set_current_mesh(full_id)
        ms.add_mesh(ms.current_mesh())
        ms.meshing_decimation_quadric_edge_collapse(targetfacenum=target_faces(level, full_faces),
                                                    preserveboundary=True, preservenormal=True,
                                                    planarquadric=True)
        ids.append(ms.current_mesh_id())
    times["lods"] = time.perf_counter() - start
    start = time.perf_counter()
    for i in ids:
        ms.get_hausdorff_distance(sampledmesh=i, targetmesh=full_id, samplevert=True, sampleface=True,
                                  samplenum=200_000)
    times["deviation"] = time.perf_counter() - start
    start = time.perf_counter()
    for i in [full_id, *ids]:
        ms.set_current_mesh(i)
        ms.save_current_mesh(str(folder / f"{i}.ply"), binary=True, save_textures=False)
    times["write"] = time.perf_counter() - start
    return times


# -- the parent: one process per scan, then the tables ------------------------------------------

def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scans", default=",".join(SCANS))
    parser.add_argument("--large", type=int, default=0, help="also a generated column of N points")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--points", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--keep", help="write each build's deliverables under this folder (to open them)")
    parser.add_argument("--runs", type=Path, default=REPO / "benchmarks" / "plan-runs",
                        help="where --large saves its measurement for the plan (benchmarks/plan.py --fit)")
    args = parser.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.points, args.threads, args.keep), default=_plain))
        return
    names = [name for name in args.scans.split(",") if name]
    runs = [(name, None) for name in names if name == "column" or (DATA / SCANS[name][0]).exists()]
    if args.large:
        runs.append(("column", args.large))
    results = []
    for name, points in runs:
        cmd = [sys.executable, __file__, "--child", name, "--threads", str(args.threads)]
        if points:
            cmd += ["--points", str(points)]
        if args.keep:
            cmd += ["--keep", args.keep]
        done = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(REPO)})
        if done.returncode:
            print(f"{name}: failed\n{done.stderr[-2000:]}", file=sys.stderr)
            continue
        result = json.loads(done.stdout.strip().splitlines()[-1])
        if points:
            result["name"] = f"column {points:,} pts"
            save_plan_run(result, args.runs)
        results.append(result)
        print_one(result)
    print_summary(results)


def _plain(value):
    """JSON for the build's dataclasses (the reconstruction report)."""
    from dataclasses import asdict

    return asdict(value)


def save_plan_run(result: dict, runs: Path) -> None:
    """The large build as a measurement of the plan's calibration (the shape benchmarks/plan.py saves):
    the workload, every stage's seconds and peak (the processes together), wall and peak."""
    recon = result.get("reconstruction") or {}
    points = result["points"]
    workload = {"points": points, "scan_bytes": 28 * points, "poisson_points": recon.get("poisson_points", 0),
                "faces": result["faces"], "depth": recon.get("depth")}
    saved = {"workload": workload,
             "stages": {s["name"]: {"seconds": s["seconds"], "peak": s["peak_rss"]} for s in result["stages"]},
             "wall": result["total"], "peak": result["peak_rss"], "notes": [], "laz": False,
             "date": time.strftime("%Y-%m-%d %H:%M"), "load": os.getloadavg()[0], "by": "pipeline.py --large"}
    runs.mkdir(parents=True, exist_ok=True)
    (runs / f"{points}-0.json").write_text(json.dumps(saved, indent=1))


def print_one(r: dict) -> None:
    src = f"{r['points']:,} input vertices -> {r['faces']:,} faces"
    print(f"\n## {r['name']} ({src}); peak memory {r['peak_rss'] / 2**30:.2f} GiB; total {r['total']:.1f} s")
    print(f"{'stage':<12} {'ours s':>8} {'calls s':>8} {'overhead s':>10} {'bare pymeshlab s':>16} "
          f"{'peak GiB':>9}")
    for s in r["stages"]:
        bare = r["bare"].get(s["name"])
        bare_text = f"{bare:.2f}" if bare is not None else "-"
        print(f"{s['name']:<12} {s['seconds']:8.2f} {s['calls']:8.2f} {s['seconds'] - s['calls']:10.2f} "
              f"{bare_text:>16} {s['peak_rss'] / 2**30:9.2f}")


GEOMETRY = ("ingest", "reconstruct", "segment", "lods", "texture", "deviation", "files", "write")
"""The stages of scan -> measured levels of detail; the deliverable builders (pdf, html) have their own
benchmarks and are left out of the overhead figure."""


def print_summary(results: list[dict]) -> None:
    print("\n## Overhead of the geometry stages: time outside the library calls, as a share of their "
          "total (target <= 25 %)")
    print(f"{'scan':<24} {'stages s':>8} {'calls s':>8} {'overhead':>9} {'bare total s':>12} {'peak GiB':>9}")
    for r in results:
        stages = [s for s in r["stages"] if s["name"] in GEOMETRY]
        total = sum(s["seconds"] for s in stages)
        calls = sum(s["calls"] for s in stages)
        bare = sum(r["bare"].values())
        print(f"{r['name']:<24} {total:8.1f} {calls:8.1f} {100 * (total - calls) / total:8.1f}% "
              f"{bare:12.1f} {r['peak_rss'] / 2**30:9.2f}")


if __name__ == "__main__":
    main()
