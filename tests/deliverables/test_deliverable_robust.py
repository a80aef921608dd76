"""A build killed mid-way (SIGTERM, SIGINT, a crash in a stage) leaves the previous deliverable untouched
and no stray files; a full disk and a read-only folder give one clear line and exit code 4."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import psutil
import pytest

from tests.conftest import REPO, cli, messages
from tests.deliverables.conftest import tree

pytestmark = pytest.mark.slow  # every test here builds a deliverable or runs a build process

# Runs the real CLI in a process of its own, with one stage (or the writer) made to announce itself
# and hang, so the test can signal it exactly there.
RUNNER = textwrap.dedent("""
    import signal, sys, time
    # a process started in the background inherits SIGINT ignored (POSIX), and Python then keeps it so
    signal.signal(signal.SIGINT, signal.default_int_handler)
    import publisher.pipeline as pipeline, publisher.output as output
    where = sys.argv.pop(1)
    if where == "poisson":  # a real child process, stuck in C where no Python signal handler runs
        import publisher.stages.reconstruct as reconstruct
        from tests.child_helpers import hang_in_c
        reconstruct.ISOLATED_POINTS = 1
        reconstruct._normals_and_surface = hang_in_c
    elif where == "tiles":  # every tile's pool worker stuck in C
        import publisher.stages.reconstruct as reconstruct
        import publisher.stages.tiles as tiles
        from tests.child_helpers import hang_in_c
        reconstruct.tile_size_for = lambda points, settings: 1.0
        tiles.reconstruct_tile = hang_in_c
    elif where == "deviation":
        def hang(*args, **kwargs):
            print("IN-STAGE", flush=True)
            time.sleep(60)
        pipeline.measure_lods = hang
    else:  # in the writer, after two files of the new deliverable are on disk
        written = []
        def slow_open(path, mode="r", *args, **kwargs):
            handle = open(path, mode, *args, **kwargs)
            written.append(path)
            if len(written) == 3:
                print("IN-STAGE", flush=True)
                time.sleep(60)
            return handle
        output.open = slow_open
    from publisher.cli import main
    sys.argv[0] = "publisher"
    main()
""")


def _children(pid: int) -> list[int]:
    return [child.pid for child in psutil.Process(pid).children(recursive=True)]


def _alive(pids: list[int]) -> list[int]:
    def running(pid: int) -> bool:
        try:
            return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False
    return [pid for pid in pids if running(pid)]


def _siblings(out):
    return sorted(p.name for p in out.parent.iterdir())


@pytest.mark.parametrize("where", ["deviation", "write", "poisson", "tiles"])
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_killed_build_leaves_the_old_output_untouched(old_output, fast_project, where, signum):
    out, before = old_output
    siblings = _siblings(out)
    process = subprocess.Popen([sys.executable, "-c", RUNNER, where, "build", str(fast_project), "-o", str(out)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
    try:
        line = process.stdout.readline()
        assert line.strip() == "IN-STAGE", process.stderr.read()
        if where == "write":
            assert any(".out.partial-" in name for name in _siblings(out))  # really mid-write
        children = _children(process.pid)
        process.send_signal(signum)
        start = time.monotonic()
        _, err = process.communicate(timeout=30)
        stopped = time.monotonic() - start
    finally:
        process.kill()
    assert process.returncode == 130, err
    if where in ("poisson", "tiles"):  # stopped within moments although the calls run for a minute
        assert children and stopped < 5, (children, stopped)
        deadline = time.monotonic() + 3  # the pool's resource tracker ends when its pipe closes
        while time.monotonic() < deadline and _alive(children):
            time.sleep(0.1)
        assert not _alive(children), "the child processes are gone too"
    assert "interrupted; the previous output, if any, is untouched" in err
    assert tree(out) == before
    assert _siblings(out) == siblings  # no staging folder left behind


def test_crash_in_a_stage_leaves_the_old_output_untouched(old_output, fast_project, monkeypatch):
    out, before = old_output
    siblings = _siblings(out)

    def crash(*args, **kwargs):
        raise RuntimeError("injected crash in the lods stage")

    monkeypatch.setattr("publisher.pipeline.make_lods", crash)
    result = cli("build", fast_project, "-o", out)
    assert result.code == 1 and "internal error: RuntimeError: injected crash" in result.err
    assert tree(out) == before and _siblings(out) == siblings


def test_crash_in_the_bag_step_leaves_the_old_output_untouched(old_output, fast_project, monkeypatch):
    out, before = old_output

    def crash(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("publisher.bag.bag_files", crash)
    result = cli("build", fast_project, "-o", out, "--bag")
    assert result.code != 0 and tree(out) == before


def test_full_disk(tiny_mount, fast_project):
    result = cli("build", fast_project, "-o", tiny_mount / "out")
    assert result.code == 4, result.err
    assert messages(result.err) == [f"publisher: error: {tiny_mount / 'out'}: no space left on the device"]
    assert os.listdir(tiny_mount) == []


def test_read_only_output_folder(tiny_mount, fast_project):
    subprocess.run(["mount", "-o", "remount,ro", str(tiny_mount)], check=True)
    result = cli("build", fast_project, "-o", tiny_mount / "out")
    assert result.code == 4
    assert "permission denied: the output folder cannot be written" in result.err
