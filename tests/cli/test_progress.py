"""Progress bars on a terminal, silence otherwise; stage timings recorded either way."""

from __future__ import annotations

import io

import pytest

from publisher.cli import Environment, run
from publisher.progress import Display, TerminalDisplay
from tests.conftest import write_project


def test_terminal_display_draws_stages():
    stream = io.StringIO()
    display = TerminalDisplay(stream)
    with display.stage("lods", total=3) as step:
        for _ in range(3):
            step()
    assert "lods" in stream.getvalue() and "3/3" in stream.getvalue()
    assert [t.name for t in display.timings] == ["lods"] and display.timings[0].peak_rss > 0


def test_silent_display_records_timings():
    display = Display()
    with display.stage("ingest"):
        pass
    assert display.timings[0].name == "ingest" and display.timings[0].seconds >= 0


@pytest.mark.slow
def test_build_on_a_terminal_shows_progress(tmp_path, small_column_ply):
    project = write_project(tmp_path, small_column_ply, depth=7,
                            extra="[texture]\nenabled = false\n[[lods.levels]]\nratio = 0.2\n")
    out, err = io.StringIO(), io.StringIO()
    code = run(["build", str(project), "-o", str(tmp_path / "out")],
               Environment(stdout=out, stderr=err, is_terminal=True))
    assert code == 0
    for stage in ("ingest", "reconstruct", "lods", "deviation", "write"):
        assert stage in err.getvalue()
    quiet = io.StringIO()
    run(["build", str(project), "-o", str(tmp_path / "out2"), "--quiet"],
        Environment(stdout=io.StringIO(), stderr=quiet, is_terminal=True))
    assert quiet.getvalue() == ""
