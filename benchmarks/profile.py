"""Where a build's time goes: a generated coloured cloud built with default settings, stage by stage.

The cloud is the sample column (publisher.synthetic.fluted_column) with ``--points`` points; the project
file is the one ``publisher init`` writes for it (``--bare``: only units, object and input, so every
setting is the built-in default). Prints wall and CPU seconds (all threads) per stage, the
reconstruction's own steps (normals, Poisson, trim, colour transfer, far-area check) and peak memory.
CPU seconds are the figure to compare on a shared machine: wall time follows the other load.

Usage: python benchmarks/profile.py [--points 350000] [--bare] [--tree PATH] [--json OUT]
(``--tree`` runs another checkout's publisher, e.g. main, for the "before" column.)
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--points", type=int, default=350_000)
    parser.add_argument("--bare", action="store_true", help="a project file with no settings at all")
    parser.add_argument("--tree", type=Path, default=REPO, help="the checkout whose publisher to profile")
    parser.add_argument("--json", type=Path, default=None, help="also save the figures here")
    return parser.parse_args()


ARGS = _arguments()
sys.path[0] = str(ARGS.tree.resolve())  # not benchmarks/: its html.py and u3d.py would shadow modules
os.environ.setdefault("SOURCE_DATE_EPOCH", "1700000000")

from publisher.config import load_project  # noqa: E402
from publisher.ingest import read_scan, write_ply  # noqa: E402
from publisher.inspect import inspect_scan  # noqa: E402
from publisher.pipeline import build  # noqa: E402
from publisher.progress import Display  # noqa: E402
from publisher.stages import reconstruct as recon  # noqa: E402
from publisher.starter import starter_toml  # noqa: E402
from publisher.synthetic import fluted_column  # noqa: E402

BARE = """units = "m"
up_axis = "z"
[object]
title = "Generated column"
identifier = "column"
licence = "CC0-1.0"
[[inputs]]
path = "column.ply"
"""


class CpuDisplay(Display):
    """The silent display, also recording the process's CPU seconds per stage."""

    def __init__(self) -> None:
        super().__init__()
        self.cpu: dict[str, float] = {}

    @contextmanager
    def stage(self, name, total=None):
        start = time.process_time()
        with super().stage(name, total) as step:
            yield step
        self.cpu[name] = self.cpu.get(name, 0.0) + time.process_time() - start


STEPS = {"normals": "estimate_normals", "poisson": "poisson", "trim": "trim",
         "colour transfer": "nearest_colours", "far-area check": "far_area_fraction"}


def _timed_steps() -> dict[str, list[float]]:
    """Wrap the reconstruction's steps (in the module, where reconstruct() looks them up)."""
    spent: dict[str, list[float]] = {}
    for label, attr in STEPS.items():
        original = getattr(recon, attr, None)
        if original is None:
            continue

        def timed(*a, _original=original, _label=label, **k):
            wall, cpu = time.perf_counter(), time.process_time()
            try:
                return _original(*a, **k)
            finally:
                spent[_label] = [time.perf_counter() - wall, time.process_time() - cpu]
        setattr(recon, attr, timed)
    return spent


def main() -> None:
    steps = _timed_steps()
    with tempfile.TemporaryDirectory(prefix="profile-") as tmp:
        folder = Path(tmp)
        (folder / "column.ply").write_bytes(write_ply(fluted_column(ARGS.points)))
        project_path = folder / "publisher.toml"
        if ARGS.bare:
            project_path.write_text(BARE)
        else:
            facts = inspect_scan(read_scan(folder / "column.ply"))
            project_path.write_text(starter_toml(facts, folder / "column.ply", project_path))
        project = load_project(project_path)
        display = CpuDisplay()
        start = time.perf_counter()
        result = build(project, folder / "out", display)
        total = time.perf_counter() - start
    r = result.reconstruction or {}
    print(f"{ARGS.points:,} points, {'bare' if ARGS.bare else 'starter'} project, tree {ARGS.tree}: "
          f"depth {r.get('depth')}, threads {project.reconstruct.threads}, {r.get('trimmed_faces', 0):,} faces "
          f"({r.get('trimmed_faces', 0) / ARGS.points:.2f} per point)")
    print(f"{'stage':<18} {'wall s':>8} {'CPU s':>8} {'peak RSS MB':>12}")
    rows = []
    for timing in display.timings:
        rows.append({"stage": timing.name, "wall": timing.seconds, "cpu": display.cpu.get(timing.name, 0.0),
                     "peak_rss_mb": timing.peak_rss / 2**20})
        print(f"{timing.name:<18} {timing.seconds:8.1f} {rows[-1]['cpu']:8.1f} {rows[-1]['peak_rss_mb']:12.0f}")
        if timing.name == "reconstruct":
            for label, (wall, cpu) in steps.items():
                print(f"  {label:<16} {wall:8.1f} {cpu:8.1f}")
                rows.append({"stage": f"reconstruct/{label}", "wall": wall, "cpu": cpu})
    cpu_total = time.process_time()
    print(f"{'total':<18} {total:8.1f} {cpu_total:8.1f}")
    if ARGS.json:
        ARGS.json.write_text(json.dumps({"points": ARGS.points, "bare": ARGS.bare, "tree": str(ARGS.tree),
                                         "reconstruction": r, "total_wall": total, "stages": rows}, indent=1))


if __name__ == "__main__":
    main()
