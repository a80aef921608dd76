"""build-all: a pool of builds, a broken project isolated, summary, resume; the same on a local Dask cluster."""

from __future__ import annotations

import json
import shutil

import pytest

from tests.conftest import cli, write_project
from tests.deliverables.conftest import FAST

pytestmark = pytest.mark.slow  # every test here builds a deliverable or runs a build process


@pytest.fixture
def collection(tmp_path, small_column_ply):
    """Three projects: a/ and b/ good, broken/ pointing at a missing scan."""
    folder = tmp_path / "projects"
    for name in ("a", "b"):
        write_project(folder / name, small_column_ply, depth=7, extra=FAST.replace("ratio = 0.25", "ratio = 0.3"))
    write_project(folder / "broken", small_column_ply.parent / "no-such-scan.ply", depth=7, extra=FAST)
    return folder


def test_build_all_delivers_two_and_reports_one(tmp_path, collection):
    out = tmp_path / "deliverables"
    result = cli("build-all", collection, "-o", out, "-j", "2", "--json")
    assert result.code == 3, result.err
    doc = json.loads(result.out)
    assert (doc["built"], doc["current"], doc["failed"]) == (2, 0, 1)
    status = {item["name"]: item for item in doc["items"]}
    assert status["a"]["status"] == status["b"]["status"] == "built"
    assert status["broken"]["status"] == "failed" and status["broken"]["exit_code"] == 2
    assert "no-such-scan.ply" in status["broken"]["error"]
    assert sorted(p.name for p in out.iterdir()) == ["a", "b"]  # nothing half-written for broken
    for name in ("a", "b"):
        assert cli("verify", out / name).code == 0
    # progress per object on stderr, a summary table on stdout
    again = cli("build-all", collection, "-o", out)
    assert again.code == 3
    assert "[3/3]" in again.err and "a: current, skipped" in again.err and "broken: FAILED" in again.err
    lines = again.out.splitlines()
    assert lines[0].split() == ["object", "status", "time", "files", "note"]
    assert lines[-1] == f"0 built, 2 current, 1 failed -> {out}"


def test_resume_rebuilds_only_what_changed(tmp_path, collection):
    out = tmp_path / "deliverables"
    shutil.rmtree(collection / "broken")
    assert cli("build-all", collection, "-o", out).code == 0
    before = {name: (out / name / "manifest.json").stat().st_mtime_ns for name in ("a", "b")}
    project = collection / "b" / "publisher.toml"
    project.write_text(project.read_text().replace("depth = 7", "depth = 6"))  # b changed
    (out / "a" / "lods" / "full.ply").unlink()  # a damaged after delivery
    result = cli("build-all", collection, "-o", out, "--json")
    assert result.code == 0, result.err
    status = {item["name"]: item["status"] for item in json.loads(result.out)["items"]}
    assert status == {"a": "built", "b": "built"}
    assert json.loads((out / "b" / "manifest.json").read_text())["parameters"]["reconstruct"]["depth"] == 6
    result = cli("build-all", collection, "-o", out, "--json")
    assert {item["status"] for item in json.loads(result.out)["items"]} == {"current"}
    assert all((out / n / "manifest.json").stat().st_mtime_ns != before[n] for n in ("a", "b"))
    forced = cli("build-all", collection, "-o", out, "--force", "--json")
    assert {item["status"] for item in json.loads(forced.out)["items"]} == {"built"}


def test_build_all_on_a_local_dask_cluster(tmp_path, collection):
    distributed = pytest.importorskip("distributed")
    shutil.rmtree(collection / "b")
    out = tmp_path / "deliverables"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as cluster:
        result = cli("build-all", collection, "-o", out, "--scheduler", cluster.scheduler_address, "--json")
    assert result.code == 3, result.err
    doc = json.loads(result.out)
    assert doc["scheduler"] == cluster.scheduler_address
    assert {i["name"]: i["status"] for i in doc["items"]} == {"a": "built", "broken": "failed"}
    assert cli("verify", out / "a").code == 0


def test_unreachable_scheduler(tmp_path, collection, monkeypatch):
    monkeypatch.setattr("publisher.batch.CONNECT_TIMEOUT", "1s")
    result = cli("build-all", collection, "-o", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:9")
    assert result.code == 2 and "--scheduler: cannot reach the Dask scheduler" in result.err


def test_a_folder_without_projects(tmp_path):
    result = cli("build-all", tmp_path, "-o", tmp_path / "out")
    assert result.code == 2 and "no projects" in result.err
