"""manifest.json, publisher verify, the sizes table and the glTF level files, on one real build."""

from __future__ import annotations

import hashlib
import json
import shutil

import pikepdf
import pytest

from publisher.ingest import read_scan
from publisher.manifest import parameters
from tests.builders.conftest_pdf import page_text
from tests.conftest import cli, sha256
from tests.deliverables.conftest import tree

pytestmark = pytest.mark.slow  # every test here builds a deliverable or runs a build process


def test_layout(built):
    names = set(tree(built))
    assert {"manifest.json", "test-column.pdf", "test-column.html", "test-column-email.zip", "html/index.html",
            "html/viewer.js", "html/model.js", "lods/full.ply", "lods/full.glb", "lods/d25.ply", "lods/d25.png",
            "lods/d25.glb", "report/deviation.json", "report/sizes.json", "report/sizes.csv",
            "report/sizes.md"} <= names


def test_manifest_lists_every_output_with_its_hash(built):
    doc = json.loads((built / "manifest.json").read_text())
    files = tree(built)
    listed = {e["path"]: e for e in doc["outputs"]}
    assert set(listed) == set(files) - {"manifest.json"}
    for name, data in files.items():
        if name != "manifest.json":
            assert listed[name] == {"path": name, "sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}


def test_manifest_inputs_parameters_software(built, full_project, small_column_ply):
    doc = json.loads((built / "manifest.json").read_text())
    assert doc["project"] == {"path": "publisher.toml", "sha256": sha256(full_project),
                              "size": full_project.stat().st_size}
    [entry] = doc["inputs"]
    assert entry["sha256"] == sha256(small_column_ply) and entry["size"] == small_column_ply.stat().st_size
    assert entry["path"].endswith("column.ply") and not entry["path"].startswith("/")
    p = doc["parameters"]
    assert p["reconstruct"]["depth"] == 7 and p["reconstruct"]["threads"] == 1
    assert p["texture"]["size"] == 256 and p["pdf"]["engine"] == "native"
    assert p["lods"]["levels"][0]["ratio"] == 0.25 and p["html"]["max_levels"] == 3  # defaults too
    assert p["outputs"]["lod_meshes"] == ["ply", "glb"] and "base_dir" not in p
    software = doc["software"]
    assert software["heritage-publisher"] and software["pymeshlab"] and software["pikepdf"]
    assert software["three.js"].startswith("r1") and software["pdf engine"] == "native"
    assert "reportlab" in software and "tex" not in software and "bagit" not in software  # what ran
    text = " ".join(page_text(built / "test-column.pdf").split())  # the provenance page: the same versions
    for name in ("heritage-publisher", "pymeshlab", "pikepdf", "reportlab", "pdf engine"):
        assert f"{name} {software[name]}" in text
    assert doc["built"] == "2023-11-14T22:13:20Z" and doc["source_date_epoch"] == 1700000000
    assert doc["object"]["identifier"] == "test-column" and doc["object"]["licence"] == "CC0-1.0"
    assert str(built.parent) not in (built / "manifest.json").read_text()  # no machine-specific paths


def test_owner_password_is_not_recorded(full_project):
    from publisher.config import load_project

    project = load_project(full_project)
    project = project.model_copy(update={"pdf": project.pdf.model_copy(update={"owner_password": "s3cret"})})
    assert "s3cret" not in json.dumps(parameters(project))


def test_timestamps_come_from_source_date_epoch(built):
    with pikepdf.open(built / "test-column.pdf") as pdf:
        assert str(pdf.docinfo["/CreationDate"]).startswith("D:20231114221320")


def test_verify_accepts_the_delivered_folder(built):
    result = cli("verify", built)
    assert result.code == 0, result.out + result.err
    assert "ok, " in result.out and "files match manifest.json" in result.out


def test_verify_names_a_changed_byte_a_missing_file_and_an_added_one(tmp_path, built):
    out = tmp_path / "copy"
    shutil.copytree(built, out)
    ply = out / "lods" / "d25.ply"
    data = bytearray(ply.read_bytes())
    data[-1] ^= 0x01  # one bit of the last face
    ply.write_bytes(bytes(data))
    result = cli("verify", out)
    assert result.code == 5 and "changed: lods/d25.ply" in result.out
    (out / "test-column-email.zip").unlink()
    (out / "notes.txt").write_text("added after delivery")
    result = cli("verify", out, "--json")
    doc = json.loads(result.out)
    assert result.code == 5 and not doc["ok"]
    assert doc["changed"] == ["lods/d25.ply"] and doc["missing"] == ["test-column-email.zip"]
    assert doc["unexpected"] == ["notes.txt"]


def test_verify_needs_a_manifest(tmp_path):
    result = cli("verify", tmp_path)
    assert result.code == 2 and "no manifest.json" in result.err


def test_sizes_table_measures_the_files(built):
    files = tree(built)
    doc = json.loads(files["report/sizes.json"])
    rows = {r["level"]: r for r in doc["levels"]}
    deviation = {r["name"]: r for r in json.loads(files["report/deviation.json"])["levels"]}
    assert set(rows) == {"full", "d25"}
    for name, row in rows.items():
        assert row["ply"] == len(files[f"lods/{name}.ply"]) == deviation[name]["ply_bytes"]
        assert row["glb"] == len(files[f"lods/{name}.glb"]) and row["faces"] == deviation[name]["faces"]
        assert 0 < row["u3d_flate"] < row["u3d"]
    pdf_rows = [r for r in rows.values() if r["pdf"] is not None]
    html_rows = [r for r in rows.values() if r["html"] is not None]
    assert len(pdf_rows) == 1 and pdf_rows[0]["pdf"] == len(files["test-column.pdf"])
    assert len(html_rows) == 1 and html_rows[0]["zip"] == len(files["test-column-email.zip"])
    assert html_rows[0]["html"] == len(files["test-column.html"])
    assert html_rows[0]["html_folder"] == sum(len(v) for k, v in files.items() if k.startswith("html/"))
    assert rows["d25"]["texture"] == len(files["lods/d25.png"]) and rows["full"]["texture"] is None
    assert rows["d25"]["texture_heavier"] == (rows["d25"]["texture"] > rows["d25"]["ply"])
    with pikepdf.open(built / "test-column.pdf") as pdf:  # the PDF row is the level whose U3D it embeds
        streams = [o.read_bytes() for o in pdf.objects if isinstance(o, pikepdf.Stream)
                   and o.get("/Subtype") != "/Image" and o.read_bytes()[:4] == b"U3D\0"]
    assert [len(s) for s in streams] == [pdf_rows[0]["u3d"]]
    md = files["report/sizes.md"].decode()
    assert "| level | faces | PLY | glTF | texture | U3D | U3D (Flate) | PDF | HTML | html/ | zip |" in md
    assert files["report/sizes.csv"].decode().splitlines()[0].startswith("level,faces,ply,glb,u3d")


def test_glb_levels_read_back(built):
    import trimesh

    deviation = {r["name"]: r for r in json.loads((built / "report/deviation.json").read_text())["levels"]}
    for name in ("full", "d25"):
        ours = read_scan(built / "lods" / f"{name}.glb").mesh
        assert ours.n_faces == deviation[name]["faces"]
        ply = read_scan(built / "lods" / f"{name}.ply").mesh
        assert abs(ours.bounds() - ply.bounds()).max() < 1e-4
        scene = trimesh.load(built / "lods" / f"{name}.glb", force="scene")
        assert sum(len(g.faces) for g in scene.geometry.values()) == deviation[name]["faces"]
    textured = read_scan(built / "lods" / "d25.glb").mesh
    assert textured.texture is not None and textured.texture.size == (256, 256) and textured.uvs is not None
