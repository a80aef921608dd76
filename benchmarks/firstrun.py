"""The first build of a fresh install against the second: what numba's compilation of the u3d kernels costs.

    .venv/bin/python benchmarks/firstrun.py [--runs N] [--keep]

Each row is one ``publisher demo --small`` (the bundled sample column, a small project) in its own
process, with ``NUMBA_CACHE_DIR`` pointing at a cache made empty for this benchmark, so nothing a
developer compiled before counts:

- ``cold``: the first build on the empty cache (numba compiles every kernel it meets);
- ``u3d warm``: ``python -m u3d warm`` on a second empty cache, the step ``make setup`` runs at
  install time, then ``after setup``: the first build on that cache;
- ``warm``: one more build on a warm cache.

The cold extra is cold - warm (no set-up step) and after setup - warm (what a newcomer who ran
``make setup`` pays on the first build); the target is at most 30 s. ``--runs`` repeats the warm
build and prints the median. Run it on a quiet machine: the cold rows are CPU-bound.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _run(argv: list[str], env: dict, cwd: Path) -> float:
    t = time.perf_counter()
    run = subprocess.run(argv, env=env, cwd=cwd, capture_output=True, text=True)
    dt = time.perf_counter() - t
    if run.returncode != 0:
        sys.exit(f"firstrun: {' '.join(argv)} failed ({run.returncode}):\n{run.stderr[-2000:]}")
    return dt


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1, help="warm builds to take the median of (default 1)")
    parser.add_argument("--keep", action="store_true", help="keep the temporary caches and outputs")
    parser.add_argument("--repo", type=Path, default=REPO, help="the checkout to build with (default: this)")
    parser.add_argument("--no-cold", action="store_true", help="no build on an empty cache")
    parser.add_argument("--no-setup", action="store_true", help="skip the u3d warm rows (an older checkout)")
    args = parser.parse_args()
    repo = args.repo.resolve()
    tmp = Path(tempfile.mkdtemp(prefix="firstrun-"))
    env = dict(os.environ, PYTHONPATH=str(repo) + os.pathsep + os.environ.get("PYTHONPATH", ""),
               SOURCE_DATE_EPOCH="1700000000")
    env.pop("NUMBA_DISABLE_JIT", None)
    demo = lambda out: [sys.executable, "-m", "publisher", "demo", "--small", "--quiet", "--threads", "1",  # noqa: E731
                        "-o", str(tmp / out)]
    rows = []
    try:
        cold_env = dict(env, NUMBA_CACHE_DIR=str(tmp / "cache-cold"))
        setup_env = dict(env, NUMBA_CACHE_DIR=str(tmp / "cache-setup"))
        if not args.no_cold:
            cold = _run(demo("cold"), cold_env, repo)
            rows.append(("cold (empty cache)", cold))
        if not args.no_setup:
            setup = _run([sys.executable, "-m", "u3d", "warm"], setup_env, repo)
            rows.append(("u3d warm (empty cache)", setup))
            after = _run(demo("after"), setup_env, repo)
            rows.append(("after setup (first build)", after))
        warm_env = cold_env if not args.no_cold else setup_env
        warm = statistics.median(_run(demo(f"warm{i}"), warm_env, repo) for i in range(args.runs))
        rows.append(("warm" + (f" (median of {args.runs})" if args.runs > 1 else ""), warm))
    finally:
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"{'publisher demo --small':28} {'seconds':>9}   ({repo})")
    for name, seconds in rows:
        print(f"{name:28} {seconds:9.1f}")
    if not args.no_cold:
        print(f"{'cold extra, no setup':28} {cold - warm:9.1f}")
    if not args.no_setup:
        print(f"{'cold extra, after setup':28} {after - warm:9.1f}   (target <= 30 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
