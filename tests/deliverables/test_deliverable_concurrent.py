"""Two builds of a few hundred thousand points at the same time, two Poisson threads each: every file
byte for byte, and the same files as a one-thread build of the same project.

The builds share the machine's cores with each other (and whatever else runs), so MeshLab's threads are
scheduled differently in each; the outputs must not show it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import write_project
from tests.deliverables.conftest import EPOCH, FULL, tree

pytestmark = pytest.mark.slow

POINTS = 200_000
"""Enough points for Poisson's solver to split its work between threads at depth 8."""


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    from publisher.ingest import write_ply
    from publisher.synthetic import fluted_column

    folder = tmp_path_factory.mktemp("concurrent")
    (folder / "column.ply").write_bytes(write_ply(fluted_column(POINTS, seed=11)))
    return write_project(folder, folder / "column.ply", depth=8, extra=FULL)


def _start(project: Path, out: Path, threads: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "publisher", "build", str(project), "-o", str(out),
                             "--threads", str(threads), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True,
                            env={**os.environ, "SOURCE_DATE_EPOCH": EPOCH})


def _differing(a: dict[str, bytes], b: dict[str, bytes]) -> list[str]:
    return sorted(set(a) ^ set(b)) + [name for name in sorted(set(a) & set(b)) if a[name] != b[name]]


def test_concurrent_multithreaded_builds_are_byte_identical(tmp_path, project):
    runs = [_start(project, tmp_path / name, threads=2) for name in ("a", "b")]
    try:
        for run in runs:
            _, err = run.communicate(timeout=1800)
            assert run.returncode == 0, err
    finally:
        for run in runs:
            if run.poll() is None:
                run.kill()
    a, b = tree(tmp_path / "a"), tree(tmp_path / "b")
    assert {"lods/full.ply", "lods/d25.ply", "test-column.pdf", "test-column.html"} <= set(a)
    assert not _differing(a, b), f"concurrent builds differ: {_differing(a, b)}"
    one = _start(project, tmp_path / "one", threads=1)
    _, err = one.communicate(timeout=1800)
    assert one.returncode == 0, err
    one_thread = tree(tmp_path / "one")
    manifests = [json.loads(files.pop("manifest.json")) for files in (a, one_thread)]
    for manifest in manifests:
        del manifest["parameters"]["reconstruct"]["threads"]  # the setting itself, recorded as given
    assert manifests[0] == manifests[1]
    assert not _differing(a, one_thread), "two threads and one thread differ"
