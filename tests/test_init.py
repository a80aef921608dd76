"""publisher init: a valid, commented starter project file with the scan's statistics."""

from __future__ import annotations

import tomllib

from publisher.config import Project, load_project
from publisher.starter import guess_units, suggest_depth
from tests.conftest import cli, sha256


def test_starter_is_valid_and_commented(tmp_path, small_column_ply):
    target = tmp_path / "publisher.toml"
    before = sha256(small_column_ply)
    result = cli("init", small_column_ply, "-o", target)
    assert result.code == 0, result.err
    text = target.read_text()
    project = load_project(target)
    assert project.input_paths()[0].resolve() == small_column_ply.resolve()
    assert "40,000 vertices" in text and "suggested Poisson depth" in text
    assert [lv.ratio for lv in project.lods.levels] == [0.75, 0.5, 0.25, 0.1, 0.01]
    # every option of the schema's sections appears with its docstring as a comment
    for name, field in Project.model_fields["reconstruct"].annotation.model_fields.items():
        assert f"\n{name} = " in text
        first_line = field.description.splitlines()[0].strip()
        assert first_line in text, name
    assert sha256(small_column_ply) == before


def test_init_refuses_to_overwrite(tmp_path, small_column_ply):
    target = tmp_path / "publisher.toml"
    target.write_text("keep me")
    result = cli("init", small_column_ply, "-o", target)
    assert result.code == 4 and target.read_text() == "keep me"
    assert cli("init", small_column_ply, "-o", target, "--force").code == 0
    tomllib.loads(target.read_text())


def test_suggestions():
    # cells about two spacings across (two faces per point): 2**9 cells of 6 mm across 3.2 m
    assert suggest_depth(3.2, 0.003) == 9 and suggest_depth(3.2, 0.0015) == 10
    assert suggest_depth(1.0, 1.0) == 8 and suggest_depth(1e6, 1e-3) == 14  # the paper's 8 to 14
    assert guess_units(3.0) == "m" and guess_units(2500.0) == "mm"
