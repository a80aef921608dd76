"""The build's plan against what the build then does: calibration, and predicted beside measured.

    .venv/bin/python benchmarks/plan.py --calibrate            # measure, fit, write publisher/calibration.json
    .venv/bin/python benchmarks/plan.py --check 5000000        # plan vs measured for a 5M-point column
    .venv/bin/python benchmarks/plan.py --check 20000000 --laz # the same cloud written as LAZ
    .venv/bin/python benchmarks/plan.py --fit                  # fit the saved runs again
    .venv/bin/python benchmarks/plan.py --stop 20000000        # SIGTERM 30 s into Poisson: time to exit

Every measurement is saved in benchmarks/plan-runs/ (the calibration's evidence, committed) and the fit
uses all of them, so runs made at different times (a 20M cloud takes most of an hour) add up.

Each run generates the sample column (publisher.demo.prepare_sample) with N points, writes a project with
``publisher init`` (its defaults: the density's depth, five levels, PDF and page) and builds it with
``publisher build --json`` in a child process. The parent reads the child's progress events (which
stage runs) and samples the resident memory of the whole process tree (the build and its child
processes) every 0.1 s, so each stage gets its wall time and the peak memory of the build while it ran.

``--calibrate`` runs the sizes of ``--sizes`` (each at init's depth, the last also at two levels less, so
the Poisson points differ from the input points), fits every stage's seconds and bytes above the scan's
own as non-negative combinations of (1, points, Poisson points, faces) and writes the calibration with
this machine's cores and memory. ``--check`` prints the plan's figures and the measured ones side by side.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)  # not benchmarks/: its html.py and u3d.py would shadow the modules of that name


def _tree_rss(pid: int) -> int:
    import psutil

    try:
        root = psutil.Process(pid)
        return sum(p.memory_info().rss for p in [root, *root.children(recursive=True)])
    except psutil.Error:
        return 0


def measured_build(project: Path, out: Path, extra: list[str] = ()) -> dict:
    """Build ``project`` in a child process; per stage wall time and tree peak memory, and the result."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    cmd = [sys.executable, "-m", "publisher", "build", str(project), "-o", str(out), "--json", *extra]
    child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    stages: dict[str, dict] = {}
    notes: list[str] = []
    plans: list[dict] = []
    current = ["start"]
    peaks: dict[str, int] = {}
    last = [0]  # the latest sample: a stage shorter than the sampling interval has at least that

    def read_events() -> None:
        for line in child.stderr:
            try:
                event = json.loads(line)
            except ValueError:
                continue
            if event.get("event") == "start":
                current[0] = event["stage"]
                peaks[event["stage"]] = max(peaks.get(event["stage"], 0), last[0])
            elif event.get("event") == "end":
                stages[event["stage"]] = {"seconds": event["seconds"]}
                current[0] = "between"
            elif event.get("event") == "note":
                notes.append(event["text"])
                if "plan" in event.get("data", {}):
                    plans.append(event["data"]["plan"])

    reader = threading.Thread(target=read_events, daemon=True)
    reader.start()
    start = time.perf_counter()
    overall = 0
    while child.poll() is None:
        rss = last[0] = _tree_rss(child.pid)
        overall = max(overall, rss)
        peaks[current[0]] = max(peaks.get(current[0], 0), rss)
        time.sleep(0.1)
    wall = time.perf_counter() - start
    reader.join(5)
    stdout = child.stdout.read()
    if child.returncode:
        raise SystemExit(f"build of {project} failed ({child.returncode}): {stdout[-2000:]}")
    result = json.loads(stdout)
    for name, stage in stages.items():
        stage["peak"] = peaks.get(name, 0)
    return {"stages": stages, "wall": wall, "peak": overall, "notes": notes, "result": result,
            "plan": plans[0] if plans else None}


def prepared(folder: Path, points: int, depth_drop: int = 0, laz: bool = False) -> tuple[Path, dict]:
    """A generated column of ``points`` points with init's project file (depth lowered by ``depth_drop``);
    returns (project file, the workload's figures)."""
    from publisher.cli import run
    from publisher.demo import prepare_sample

    sample = prepare_sample(folder / "sample", points)
    scan = sample.parent / "column.ply"
    if laz:
        scan = _as_laz(scan)
    project = folder / "publisher.toml"
    run(["init", str(scan), "-o", str(project), "--quiet"])
    text = project.read_text()
    depth = int(re.search(r"^depth = (\d+)", text, re.M).group(1))
    if depth_drop:
        depth -= depth_drop
        text = re.sub(r"^depth = \d+", f"depth = {depth}", text, flags=re.M)
    text = text.replace('memory = "75%"', 'memory = "100%"')  # the run measures; the plan must not stop it
    # the generated column is ours: its levels are written (lods/), to look at what the build made
    text = re.sub(r'^redistribution = "auto"', 'redistribution = "allowed"', text, flags=re.M)
    project.write_text(text)
    return project, {"points": points, "depth": depth}


def _as_laz(ply: Path) -> Path:
    import laspy
    import numpy as np

    from publisher.ingest import read_scan

    mesh = read_scan(ply).mesh
    header = laspy.LasHeader(point_format=2, version="1.2")
    header.scales = np.array([1e-4, 1e-4, 1e-4])
    header.offsets = mesh.vertices.min(axis=0)
    las = laspy.LasData(header)
    las.x, las.y, las.z = (mesh.vertices[:, i] for i in range(3))
    for i, name in enumerate(("red", "green", "blue")):
        setattr(las, name, mesh.colors[:, i].astype(np.uint16) * 257)
    path = ply.with_suffix(".laz")
    las.write(path)
    return path


def workload_of(run: dict, project: Path):
    """The workload the build's own report gives (the real Poisson points and faces) and the scan's bytes."""
    from publisher.plan import Workload

    result = run["result"]
    recon = result["reconstruction"] or {}
    share = ((run.get("plan") or {}).get("workload") or {}).get("tiled_share", 1.0)  # as the build planned it
    return Workload(result["input_points"], _held(project), recon.get("poisson_points", 0),
                    result["levels"][0]["faces"], recon.get("depth"), share)


def measure(points: int, drop: int, folder: Path, runs: Path, laz: bool = False) -> dict:
    """Build a generated column (init's defaults, depth lowered by ``drop``) and save the measurement as
    ``runs/<points>-<drop>[-laz].json``: the workload, every stage's seconds and peak, wall and peak."""
    work = folder / f"c{points}-{drop}{'-laz' if laz else ''}"
    project, _ = prepared(work, points, drop, laz)
    run = measured_build(project, work / "out")
    w = workload_of(run, project)
    saved = {"workload": w.__dict__, "stages": run["stages"], "wall": run["wall"], "peak": run["peak"],
             "notes": run["notes"], "laz": laz, "date": time.strftime("%Y-%m-%d %H:%M"),
             "load": os.getloadavg()[0]}
    runs.mkdir(parents=True, exist_ok=True)
    (runs / f"{points}-{drop}{'-laz' if laz else ''}.json").write_text(json.dumps(saved, indent=1))
    print(f"measured {points:,} points, depth drop {drop}: {run['wall']:.0f} s, peak {run['peak'] / 1e9:.2f} GB",
          flush=True)
    return saved


def stop_during_poisson(points: int, folder: Path, after: float = 30.0) -> None:
    """SIGTERM ``after`` seconds into the reconstruction of a column of ``points``: time to exit, exit
    code, and what is left (the output folder and any staging folder beside it must be absent)."""
    import signal

    project, _ = prepared(folder / "stop", points)
    out = folder / "stop" / "out"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    child = subprocess.Popen([sys.executable, "-m", "publisher", "build", str(project), "-o", str(out), "--json"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    for line in child.stderr:
        if '"start"' in line and '"reconstruct"' in line:
            break
    time.sleep(after)
    import psutil

    children = psutil.Process(child.pid).children(recursive=True)
    inside = [p.cmdline()[-2:] for p in children]
    sent = time.perf_counter()
    child.send_signal(signal.SIGTERM)
    child.wait()
    took = time.perf_counter() - sent
    left = sorted(p.name for p in out.parent.iterdir() if p.name.startswith(out.name))

    def alive() -> list:
        return [p for p in children if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]

    strays = [(p.pid, " ".join(p.cmdline())[-60:]) for p in alive()]
    while alive() and time.perf_counter() - sent < 30:
        time.sleep(0.1)
    gone = time.perf_counter() - sent
    print(f"\n## SIGTERM {after:.0f} s into the reconstruction of {points:,} points (child: {inside})")
    print(f"exit code {child.returncode} after {took:.1f} s; left beside the output: {left or 'nothing'}; "
          f"child processes still running at the exit: {strays or 'none'}; "
          f"{'all gone' if not alive() else 'still running'} {gone:.1f} s after the signal")


def fit(runs_folder: Path) -> None:
    """Fit every stage of the saved runs and write publisher/calibration.json."""
    import numpy as np
    from scipy.optimize import nnls

    from publisher.plan import (
        CALIBRATION_FILE,
        FEATURES,
        THREADED,
        Calibration,
        Workload,
        machine_cores,
        machine_memory,
    )

    runs = [json.loads(p.read_text()) for p in sorted(runs_folder.glob("*.json"))]
    for run in runs:
        run["workload"] = Workload(**run["workload"])
    names = list(dict.fromkeys(name for r in runs for name in r["stages"]))
    x = np.array([r["workload"].features() for r in runs])
    scale = x.max(axis=0)
    scale[scale == 0] = 1
    stages = {}
    for name in names:
        seconds = np.array([r["stages"].get(name, {}).get("seconds", 0.0) for r in runs])
        # a tiled reconstruction holds its share of the whole one's memory (publisher.plan.estimate)
        share = np.array([r["workload"].tiled_share if name in THREADED else 1.0 for r in runs])
        extra = np.array([max(r["stages"].get(name, {}).get("peak", 0) - r["workload"].scan_bytes, 0)
                          for r in runs], float) / share
        cs, _ = nnls(x / scale, seconds)
        cb, _ = nnls(x / scale, extra)
        stages[name] = (tuple(float(v) for v in cs / scale), tuple(float(v) for v in cb / scale))
    calibration = Calibration(stages, {"cores": machine_cores(), "memory": machine_memory(),
                                       "date": time.strftime("%Y-%m-%d"),
                                       "runs": [{"points": r["workload"].points, "depth": r["workload"].depth,
                                                 "poisson_points": r["workload"].poisson_points,
                                                 "faces": r["workload"].faces, "wall": round(r["wall"], 1),
                                                 "tiled_share": round(r["workload"].tiled_share, 3),
                                                 "peak": r["peak"], "load": round(r.get("load", 0), 1)}
                                                for r in runs]})
    CALIBRATION_FILE.write_text(json.dumps(calibration.to_json(), indent=1) + "\n")
    load_calibration_cache_clear()
    print(f"wrote {CALIBRATION_FILE} from {len(runs)} runs (features {', '.join(FEATURES)})")
    for run in runs:
        print_side_by_side(run)


def load_calibration_cache_clear() -> None:
    from publisher.plan import load_calibration

    load_calibration.cache_clear()


def _held(project: Path) -> int:
    from publisher.config import load_project
    from publisher.ingest import read_scan
    from publisher.plan import held_bytes

    return held_bytes(read_scan(load_project(project).input_paths()[0]).mesh)


def print_side_by_side(run: dict) -> None:
    from publisher.plan import estimate, machine_memory

    w = run["workload"]
    plan = estimate(w, machine_memory())
    planned = {s.name: s for s in plan.stages}
    print(f"\n## {w.points:,} points, depth {w.depth}, Poisson points {w.poisson_points:,}, {w.faces:,} faces; "
          f"scan {w.scan_bytes / 1e9:.2f} GB")
    print(f"{'stage':<12} {'planned s':>10} {'measured s':>10} {'planned GB':>10} {'measured GB':>11}")
    for name, stage in run["stages"].items():
        p = planned.get(name)
        print(f"{name:<12} {p.seconds if p else 0:10.1f} {stage['seconds']:10.1f} "
              f"{(p.peak_bytes if p else 0) / 1e9:10.2f} {stage['peak'] / 1e9:11.2f}")
    print(f"{'total':<12} {plan.seconds:10.1f} {run['wall']:10.1f} {plan.peak_bytes / 1e9:10.2f} "
          f"{run['peak'] / 1e9:11.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--calibrate", action="store_true",
                        help="measure --sizes (and the last at depth - 2), then fit")
    parser.add_argument("--sizes", default="250000,1000000,5000000")
    parser.add_argument("--check", type=int, default=0, help="plan vs measured for a column of N points")
    parser.add_argument("--laz", action="store_true", help="with --check: the cloud written as LAZ")
    parser.add_argument("--runs", type=Path, default=REPO / "benchmarks" / "plan-runs",
                        help="where measurements are saved and fitted from (default benchmarks/plan-runs)")
    parser.add_argument("--fit", action="store_true", help="only fit the saved runs")
    parser.add_argument("--stop", type=int, default=0, help="SIGTERM during Poisson on a column of N points")
    parser.add_argument("--keep", help="work in this folder (kept) instead of a temporary one")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(args.keep or tmp)  # --keep: the builds stay there, to open their deliverables
        folder.mkdir(parents=True, exist_ok=True)
        if args.calibrate:
            sizes = [int(v) for v in args.sizes.split(",")]
            for points, drop in [(n, 0) for n in sizes] + [(sizes[-1], 2)]:
                measure(points, drop, folder, args.runs)
        if args.stop:
            stop_during_poisson(args.stop, folder)
        if args.check:
            run = measure(args.check, 0, folder, args.runs, args.laz)
            run["workload"] = __import__("publisher.plan", fromlist=["Workload"]).Workload(**run["workload"])
            print_side_by_side(run)
    if args.calibrate or args.fit:
        fit(args.runs)


if __name__ == "__main__":
    main()
