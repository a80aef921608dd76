"""Two builds from the same inputs, same SOURCE_DATE_EPOCH: every file byte for byte; BagIt bags;
the licence keeping the level meshes out."""

from __future__ import annotations

import json

import pytest

from publisher.builders.pdf.latex import tex_program
from tests.conftest import cli, write_project
from tests.deliverables.conftest import FAST, build, tree

pytestmark = pytest.mark.slow  # every test here builds a deliverable or runs a build process


def _same_files(a: dict[str, bytes], b: dict[str, bytes]) -> None:
    assert sorted(a) == sorted(b)
    differ = [name for name in a if a[name] != b[name]]
    assert not differ, f"not reproducible: {differ}"


def test_two_builds_are_byte_identical(tmp_path, built, full_project):
    """Every file: level meshes, textures, report, PDF (native engine), HTML folder, single file, zip."""
    build(full_project, tmp_path / "again")
    again = tree(tmp_path / "again")
    assert {"test-column.pdf", "test-column.html", "test-column-email.zip", "html/index.html"} <= set(again)
    _same_files(tree(built), again)


@pytest.mark.parametrize("program", ["lualatex", "pdflatex"])
def test_latex_pdf_is_byte_identical(tmp_path, epoch, small_column_ply, program):
    if tex_program(program) is None:
        pytest.skip(f"{program} with media9 is not installed")
    extra = FAST.replace("[pdf]\nenabled = false", f'[pdf]\nengine = "latex"\ntex_engine = "{program}"')
    project = write_project(tmp_path / "p", small_column_ply, depth=7, extra=extra)
    build(project, tmp_path / "a")
    build(project, tmp_path / "b")
    a, b = tree(tmp_path / "a"), tree(tmp_path / "b")
    assert "test-column.pdf" in a
    assert json.loads(a["manifest.json"])["software"]["pdf engine"] == f"latex ({program})"
    _same_files(a, b)


def test_bag_holds_the_same_deliverable(tmp_path, built, full_project):
    import bagit

    build(full_project, tmp_path / "bag", "--bag")
    bag = tmp_path / "bag"
    assert sorted(p.name for p in bag.iterdir()) == ["bag-info.txt", "bagit.txt", "data", "manifest-sha256.txt",
                                                     "tagmanifest-sha256.txt"]
    bagit.Bag(str(bag)).validate()
    info = bagit.Bag(str(bag)).info
    assert info["External-Identifier"] == "test-column" and info["License"] == "CC0-1.0"
    assert info["Rights-Statement"] == "CC0-1.0" and info["Bagging-Date"] == "2023-11-14"
    assert info["License-URL"] == "https://creativecommons.org/publicdomain/zero/1.0/"
    payload, plain = tree(bag / "data"), tree(built)
    del payload["manifest.json"], plain["manifest.json"]  # differ in outputs.bag only
    _same_files(payload, plain)
    result = cli("verify", bag)
    assert result.code == 0 and "the bag is valid" in result.out
    (bag / "data" / "report" / "deviation.md").write_text("edited")
    result = cli("verify", bag, "--json")
    doc = json.loads(result.out)
    assert result.code == 5 and doc["changed"] == ["data/report/deviation.md"] and doc["bag"].startswith("invalid")


def test_in_copyright_licence_keeps_the_level_meshes_out(tmp_path, epoch, small_column_ply, fast_project):
    text = fast_project.read_text().replace('licence = "CC0-1.0"',
                                            'licence = "https://rightsstatements.org/vocab/InC/1.0/"')
    project = tmp_path / "publisher.toml"
    project.write_text(text)
    result = build(project, tmp_path / "out")
    files = tree(tmp_path / "out")
    assert not any(name.startswith("lods/") for name in files)
    assert "lods/ is left out" in result.stderr and "does not allow redistribution" in result.stderr
    doc = json.loads(files["manifest.json"])
    assert "InC" in doc["choices"]["lods_withheld"]
    sizes = json.loads(files["report/sizes.json"])["levels"]
    assert all(row["ply"] > 0 for row in sizes)  # measured, not delivered
    assert all(row["u3d"] is None and row["pdf"] is None for row in sizes)  # no PDF: no level encoded as U3D
    project.write_text(text + '[outputs]\nredistribution = "allowed"\nlod_meshes = ["glb"]\n')
    build(project, tmp_path / "out")
    assert sorted(n for n in tree(tmp_path / "out") if n.startswith("lods/")) == ["lods/d25.glb", "lods/full.glb"]
