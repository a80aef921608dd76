"""Fixtures shared by the whole suite: generated sample data, the shared real scans, a CLI runner."""

from __future__ import annotations

import hashlib
import io
import os
import re
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

from publisher.cli import Environment, run

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.hookimpl(tryfirst=True)  # before -m deselects
def pytest_collection_modifyitems(items):
    """A test that drives Chromium (the ``browser`` or ``playwright`` fixture) runs a browser process: it
    is ``slow`` too, so ``make check`` (``-m "not slow"``) leaves it to ``make test``."""
    for item in items:
        uses = set(getattr(item, "fixturenames", ()))
        if uses & {"browser", "playwright"} and not item.get_closest_marker("slow"):
            item.add_marker(pytest.mark.slow)


def shared_scan(relative: str) -> Path:
    """Path of a real scan in ../shared/data, or skip the test when that folder is absent."""
    path = SHARED_DATA / relative
    if not path.exists():
        pytest.skip(f"shared scan {relative} not available (../shared/data is absent on this machine)")
    return path


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@dataclass
class CliResult:
    code: int
    out: str
    err: str


PROGRESS_LINE = re.compile(r"^publisher: ([a-z][a-z-]*: (started|done in )|plan: )")
"""A line of the progress a build writes on stderr when it is not a terminal (publisher.progress.LineDisplay),
or its plan."""


def messages(err: str) -> list[str]:
    """The lines of ``err`` that are not progress lines: errors, warnings, notices."""
    return [line for line in err.strip().splitlines() if not PROGRESS_LINE.match(line)]


def cli(*argv: str) -> CliResult:
    """Run the publisher CLI in-process with captured streams."""
    out, err = io.StringIO(), io.StringIO()
    code = run([str(a) for a in argv], Environment(stdout=out, stderr=err, is_terminal=False))
    return CliResult(code, out.getvalue(), err.getvalue())


@pytest.fixture(scope="session")
def small_column_cloud():
    """A 40,000-point sample column (same generator as the demo, fewer points)."""
    from publisher.synthetic import fluted_column

    return fluted_column(40_000)


@pytest.fixture(scope="session")
def small_column_ply(tmp_path_factory, small_column_cloud) -> Path:
    from publisher.ingest import write_ply

    path = tmp_path_factory.mktemp("column") / "column.ply"
    path.write_bytes(write_ply(small_column_cloud))
    return path


PROJECT_TEMPLATE = """
units = "m"
[object]
title = "Test column"
identifier = "test-column"
licence = "CC0-1.0"
[[inputs]]
path = "{input}"
[reconstruct]
depth = {depth}
threads = 1
{extra}
"""


def write_project(folder: Path, input_path: Path, depth: int = 8, extra: str = "") -> Path:
    """A minimal project file in ``folder`` pointing at ``input_path``."""
    folder.mkdir(parents=True, exist_ok=True)
    project = folder / "publisher.toml"
    project.write_text(PROJECT_TEMPLATE.format(input=Path(input_path).as_posix(), depth=depth, extra=extra))
    return project


@pytest.fixture
def tiny_mount(tmp_path):
    """A 512 kB tmpfs (root only): a real full disk and, remounted read-only, a real unwritable folder."""
    mount = tmp_path / "mnt"
    mount.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=512k", "tmpfs", str(mount)],
                                           capture_output=True).returncode:
        pytest.skip("needs root and tmpfs mounts")
    yield mount
    subprocess.run(["umount", str(mount)], check=False)
