"""publisher init: a valid, commented starter project file with the scan's statistics."""

from __future__ import annotations

import os
import re
import stat
import tomllib
from pathlib import Path

import pytest
from pydantic import BaseModel

from publisher.config import Project, load_project, project_from_dict
from publisher.starter import guess_units, scan_name, suggest_depth
from tests.conftest import cli, sha256

SECTIONS = ("[object]", "[object.acquisition]", "[[inputs]]", "[reconstruct]", "[lods]", "[[lods.levels]]",
            "[texture]", "[html]", "[pdf]", "[outputs]", "[budget]", "[report]", "[style]", "[segmentation]",
            "[segmentation.auto]",
            "#[[segments]]")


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


def test_units_only_when_the_format_says_them():
    """glTF and E57 fix metres; PLY, OBJ, XYZ and LAS do not, and a reconstruction's scale may be
    arbitrary."""
    assert guess_units("gltf") == guess_units("e57") == "m"
    assert {guess_units(f) for f in ("ply", "obj", "xyz", "las")} == {"unknown"}


def _section_models():
    """(table name, model) of every section the schema has, nested ones too."""
    found = []

    def walk(prefix: str, model: BaseModel):
        for key in type(model).model_fields:
            value = getattr(model, key, None)
            if isinstance(value, BaseModel):
                found.append((f"{prefix}{key}", value))
                walk(f"{prefix}{key}.", value)

    walk("", Project.model_construct())
    return found


def test_starter_has_every_section_and_option(tmp_path, small_column_ply):
    target = tmp_path / "publisher.toml"
    assert cli("init", small_column_ply, "-o", target).code == 0
    text = target.read_text()
    for header in SECTIONS:
        assert f"\n{header}\n" in text, header
    for table, model in _section_models():
        body = text.split(f"\n[{table}]\n", 1)[1]
        for key, info in type(model).model_fields.items():
            if isinstance(getattr(model, key), BaseModel):
                continue
            if (table, key) == ("lods", "levels"):
                assert "\n[[lods.levels]]\nratio = 0.75\n" in body
            else:
                assert f"\n{key} = " in f"\n{body}" or f"\n# {key} = " in f"\n{body}", (table, key)
            assert info.description.splitlines()[0].strip() in text, (table, key)
    # the commented example, uncommented, is a valid project with two segments split half-way up
    data = tomllib.loads(text + _example(text, "#[[segments]]"))
    project = project_from_dict(data, source=target)
    assert [s.id for s in project.segments] == ["lower", "upper"]
    assert project.segments[0].rule.max == project.segments[1].rule.min


def _example(text: str, header: str) -> str:
    """The commented-out example that starts at ``header``, uncommented: its lines "#key = ..." and "#"
    up to the next comment paragraph (comments proper are "# ...")."""
    lines = []
    for line in text.split(f"\n{header}\n", 1)[1].splitlines():
        if not line.startswith("#") or line.startswith("# "):
            break
        lines.append(line[1:])
    return "\n" + header[1:] + "\n" + "\n".join(lines) + "\n"


def test_starter_has_commented_views_and_annotations(tmp_path, small_column_ply):
    """The [[views]] and [[annotations]] examples list every option with its docstring, point to
    ``publisher annotate``, and uncommented (an annotation looking through the example view) validate."""
    from publisher.config import AnnotationImageSpec, AnnotationSpec, NamedViewSpec

    target = tmp_path / "publisher.toml"
    assert cli("init", small_column_ply, "-o", target).code == 0
    text = target.read_text()
    assert load_project(target).annotations == () and load_project(target).views == ()
    assert "publisher annotate publisher.toml --at X Y Z" in text
    for prefix, model in (("", NamedViewSpec), ("", AnnotationSpec), ("image.", AnnotationImageSpec)):
        for key, info in model.model_fields.items():
            first = " ".join(info.description.split())[:40].rsplit(" ", 1)[0]
            assert f"#   {prefix}{key}: " in text, (model.__name__, key)
            assert first in " ".join(line.lstrip("# ") for line in text.splitlines()), (model.__name__, key)
    examples = _example(text, "#[[views]]") + _example(text, "#[[annotations]]")
    project = project_from_dict(tomllib.loads(text + examples), source=target)
    (view,), (note,) = project.views, project.annotations
    assert note.view == view.id and note.position is not None and note.links[0].url.startswith("https://")
    added = text.split("\n# Named cameras", 1)[1].splitlines()[1:]
    assert all(line.startswith("#") for line in added if line.strip())  # commented out: the file is as valid
    assert max(len(line) for line in added) <= 100


def test_starter_has_commented_sections_and_elevations(tmp_path, small_column_ply):
    """The [[sections]] and [[elevations]] examples list every option and, uncommented in a file that
    states its units, validate."""
    from publisher.config import ElevationSpec, SectionSpec

    target = tmp_path / "publisher.toml"
    assert cli("init", small_column_ply, "-o", target).code == 0
    text = target.read_text()
    for model in (SectionSpec, ElevationSpec):
        for key in model.model_fields:
            assert f"#   {key}: " in text, (model.__name__, key)
    with_units = re.sub(r'(?m)^units = "[a-z]+"$', 'units = "m"', text)
    project = project_from_dict(tomllib.loads(with_units + _example(text, "#[[sections]]")), source=target)
    (section,), (elevation,) = project.sections, project.elevations
    assert section.axis == project.up_axis.lstrip("-") and elevation.side == "front"


@pytest.mark.parametrize("name, stem", [
    ("statue_scan.copc.laz", "statue_scan"), ("statue_scan.laz", "statue_scan"), ("facade.e57", "facade"),
    ("bust.PLY", "bust"), ("cloud.xyz.gz", "cloud"), ("scan.tar.gz", "scan"), ("mask.gltf", "mask"),
    ("v1.2_relief.obj", "v1.2_relief"), ("points.pts.txt", "points"), ("model.glb", "model"),
])
def test_scan_name_drops_every_scan_suffix(name, stem):
    assert scan_name(Path(name)) == stem


def test_title_and_identifier_from_a_copc_file(tmp_path, small_column_cloud):
    import laspy

    scan = tmp_path / "statue_scan.copc.laz"
    las = laspy.create(point_format=2, file_version="1.2")
    las.header.scales = [0.0001] * 3
    points = small_column_cloud.vertices[::10]
    las.x, las.y, las.z = points[:, 0], points[:, 1], points[:, 2]
    las.write(scan)
    target = tmp_path / "publisher.toml"
    assert cli("init", scan, "-o", target).code == 0
    project = load_project(target)
    assert (project.object.title, project.object.identifier, project.units) == ("statue scan", "statue_scan",
                                                                                "unknown")


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_starter_is_written_with_the_users_umask(tmp_path, small_column_ply, umask, mode):
    target = tmp_path / "publisher.toml"
    old = os.umask(umask)
    try:
        assert cli("init", small_column_ply, "-o", target).code == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(target.stat().st_mode) == mode
    assert [p.name for p in tmp_path.iterdir()] == ["publisher.toml"]  # no temporary file left


@pytest.mark.slow
def test_starter_builds_as_written(tmp_path):
    """init on a small generated cloud, then build the file untouched (one thread from the command line)."""
    from publisher.ingest import write_ply
    from publisher.synthetic import fluted_column

    scan = tmp_path / "column_scan.ply"
    scan.write_bytes(write_ply(fluted_column(6_000)))
    target = tmp_path / "publisher.toml"
    assert cli("init", scan, "-o", target).code == 0
    result = cli("build", target, "-o", tmp_path / "out", "--threads", "1", "--json")
    assert result.code == 0, result.err
    assert (tmp_path / "out" / "column_scan.pdf").is_file()
    assert (tmp_path / "out" / "column_scan.html").is_file()
    assert load_project(target).units == "unknown"


def test_init_prints_its_plan_and_suggests_a_depth_that_fits(tmp_path, monkeypatch):
    """On a machine too small for the density's depth, init writes the largest depth whose plan fits,
    says why in the file and warns; on a roomy one it writes the density's depth with its plan."""
    import publisher.plan as plan
    from publisher.ingest import read_scan, write_ply
    from publisher.inspect import inspect_scan
    from publisher.starter import expected_faces, starter_toml
    from publisher.synthetic import fluted_column

    small_column_ply = tmp_path / "column.ply"
    small_column_ply.write_bytes(write_ply(fluted_column(160_000)))  # the density's depth 9: 8 is below it
    scan = read_scan(small_column_ply)
    facts = inspect_scan(scan)
    extent = max(hi - lo for lo, hi in zip(facts.bounds_min, facts.bounds_max))
    depth = suggest_depth(extent, facts.point_spacing)
    faces = expected_faces(scan.mesh, depth)
    held = plan.held_bytes(scan.mesh)
    peaks = {d: plan.estimate(plan.cloud_workload(scan.mesh.vertices, held, d, faces // 4 ** (depth - d)), 1).peak_bytes
             for d in (depth - 1, depth)}
    assert peaks[depth - 1] < peaks[depth]  # the calibration grows with the work
    roomy = starter_toml(facts, small_column_ply, tmp_path / "a.toml", scan)
    assert f"\ndepth = {depth}\n" in roomy and f"#   depth {depth}: " in roomy and "at most" in roomy
    # a machine whose 75 % lies between the two plans' peaks
    monkeypatch.setattr(plan, "machine_memory", lambda: int((peaks[depth - 1] + peaks[depth]) / 2 / 0.75))
    with pytest.warns(UserWarning, match=f"Poisson depth {depth} would need"):
        tight = starter_toml(facts, small_column_ply, tmp_path / "b.toml", scan)
    assert f"\ndepth = {depth - 1}\n" in tight
    assert f"depth {depth} (the density's) needs about" in tight and f"depth {depth - 1}, suggested" in tight
    project_from_dict(tomllib.loads(tight), source=tmp_path / "b.toml", base_dir=tmp_path)
