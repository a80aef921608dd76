"""The e-mail budget: a smaller budget picks a smaller level (or texture), and the zip fits."""

from __future__ import annotations

import json

import pytest

from publisher.config import load_project
from publisher.errors import ConfigError
from tests.conftest import cli, write_project

pytestmark = pytest.mark.slow  # every test here builds a deliverable or runs a build process

LEVELS = """
[texture]
size = 512
[pdf]
enabled = false
[[lods.levels]]
ratio = 0.5
[[lods.levels]]
ratio = 0.1
"""


@pytest.fixture(scope="module")
def project(tmp_path_factory, small_column_ply):
    return write_project(tmp_path_factory.mktemp("budget"), small_column_ply, depth=7, extra=LEVELS)


def _build(project, out, budget):
    result = cli("build", project, "-o", out, "--budget", budget, "--json")
    assert result.code == 0, result.err
    doc = json.loads(result.out)
    zip_size = (out / "test-column-email.zip").stat().st_size
    return doc["budget"], zip_size, result


@pytest.fixture(scope="module")
def nothing_fits(tmp_path_factory, project):
    """A budget nothing fits: every level is measured with the smallest texture."""
    return _build(project, tmp_path_factory.mktemp("none") / "out", "10kB")


def test_nothing_fits_warns_and_still_delivers(nothing_fits):
    budget, zip_size, result = nothing_fits
    assert not budget["fits"] and budget["levels"] == ["d10"] and budget["texture_size"] == 256
    assert "publisher: warning: budget: nothing fits 10.00 kB" in result.err and zip_size > 10_000
    assert [level for level, _, _ in budget["tried"]] == ["full", "d50", "d10"]


def test_smaller_budget_smaller_texture_then_smaller_level_and_the_zip_fits(tmp_path, project, nothing_fits):
    smallest = {level: size for level, texture, size in nothing_fits[0]["tried"]}  # each level at 256 px
    roomy, roomy_zip, _ = _build(project, tmp_path / "a", "50MB")
    assert roomy["fits"] and roomy["size"] == roomy_zip
    assert roomy["levels"] == ["full", "d50", "d10"] and roomy["texture_size"] == 512
    # a little less: the same levels with smaller textures
    limit = roomy_zip - 1
    tight, tight_zip, _ = _build(project, tmp_path / "b", str(limit))
    assert tight["fits"] and tight_zip <= limit and tight["size"] == tight_zip
    assert tight["levels"][0] == "full" and tight["texture_size"] < 512
    assert "512 px would be larger than the budget" in tight["reason"]
    # less than the full level takes with the smallest texture: a smaller level
    limit = smallest["full"] - 1
    tighter, tighter_zip, result = _build(project, tmp_path / "c", str(limit))
    assert tighter["fits"] and tighter_zip <= limit and tighter["levels"] == ["d50", "d10"]
    assert "full does not fit even with 256 px textures" in tighter["reason"]
    manifest = json.loads((tmp_path / "c" / "manifest.json").read_text())
    assert manifest["parameters"]["html"]["lods"] == tighter["levels"]  # the parameters in effect
    assert manifest["parameters"]["html"]["texture_size"] == tighter["texture_size"]
    assert manifest["choices"]["budget"]["reason"] == tighter["reason"]
    assert manifest["parameters"]["budget"]["email"] == limit
    human = cli("build", project, "-o", tmp_path / "d", "--budget", str(limit))
    assert f"budget: {tighter['reason']}" in human.out


def test_budget_in_the_project_file(tmp_path, small_column_ply):
    project = write_project(tmp_path, small_column_ply, depth=7, extra='[budget]\nemail = "9.5 MB"\n')
    assert load_project(project).budget.email == 9_500_000
    project = write_project(tmp_path, small_column_ply, depth=7, extra='[budget]\nemail = "lots"\n')
    with pytest.raises(ConfigError, match=r"budget\.email: not a size: 'lots'"):
        load_project(project)
    project = write_project(tmp_path, small_column_ply, depth=7,
                            extra='[html]\nenabled = false\n[budget]\nemail = "10MB"\n')
    with pytest.raises(ConfigError, match=r"budget\.email: the budget is for the HTML e-mail zip"):
        load_project(project)


def test_bad_budget_on_the_command_line(tmp_path, small_column_ply):
    project = write_project(tmp_path, small_column_ply, depth=7)
    result = cli("build", project, "-o", tmp_path / "out", "--budget", "ten")
    assert result.code == 2 and "publisher: error: --budget: not a size: 'ten'" in result.err
    assert not (tmp_path / "out").exists()
