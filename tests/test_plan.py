"""The plan before the work: estimates from the calibration, the memory limit, and a stop before any stage."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from publisher.cli import run
from publisher.config import LimitsSettings
from publisher.errors import ConfigError
from publisher.model import Mesh
from publisher.plan import (
    Calibration,
    Workload,
    check_plan,
    cloud_workload,
    estimate,
    held_bytes,
    load_calibration,
    plan_build,
)
from publisher.progress import JsonDisplay, LineDisplay

CAL = Calibration({"ingest": ((1.0, 1e-6, 0.0, 0.0), (0.0, 10.0, 0.0, 0.0)),
                   "reconstruct": ((0.0, 0.0, 4e-6, 2e-6), (1e8, 0.0, 300.0, 200.0))},
                  {"cores": 2})


def test_each_stage_is_linear_in_the_workload_above_the_scans_own_bytes():
    work = Workload(points=1_000_000, scan_bytes=28_000_000, poisson_points=500_000, faces=2_000_000, depth=10)
    plan = estimate(work, limit=10**12, machine=10**12, threads=2, calibration=CAL)
    ingest, recon = plan.stages
    assert ingest.seconds == pytest.approx(2.0) and ingest.peak_bytes == 28_000_000 + 10_000_000
    assert recon.seconds == pytest.approx(6.0) and recon.peak_bytes == 28_000_000 + 1e8 + 1.5e8 + 4e8
    assert plan.peak_bytes == recon.peak_bytes and plan.peak_stage == "reconstruct" and plan.fits
    assert plan.seconds == pytest.approx(8.0)


def test_a_mesh_has_no_reconstruction_and_one_thread_doubles_poissons_time(monkeypatch):
    monkeypatch.setattr("publisher.plan.machine_cores", lambda: 2)
    mesh = estimate(Workload(10, 100, 0, 20, None), 10**9, 10**9, calibration=CAL)
    assert [s.name for s in mesh.stages] == ["ingest"]
    work = Workload(1_000_000, 0, 1_000_000, 1_000_000, 10)
    one = estimate(work, 10**12, 10**12, threads=1, calibration=CAL).stages[1].seconds
    two = estimate(work, 10**12, 10**12, threads=2, calibration=CAL).stages[1].seconds
    assert one == pytest.approx(2 * two)


def test_a_plan_past_the_limit_is_one_line_naming_the_setting_and_what_fits():
    big = estimate(Workload(10**6, 0, 10**6, 4 * 10**6, 11), limit=10**9, machine=4 * 10**9, calibration=CAL)
    small = estimate(Workload(10**6, 0, 10**6 // 4, 10**6, 10), limit=10**9, machine=4 * 10**9, calibration=CAL)
    assert not big.fits and small.fits
    with pytest.raises(ConfigError) as caught:
        check_plan(big, small)
    text = str(caught.value)
    assert "\n" not in text and "limits.memory" in text
    assert "needs about 1.2 GB" in text and "in reconstruct" in text and "25 %" in text
    assert "set reconstruct.depth = 10" in text
    with pytest.raises(ConfigError, match="no Poisson depth from 8 fits"):
        check_plan(big, None)
    check_plan(small)  # fits: nothing raised


def test_the_poisson_points_are_counted_and_a_smaller_depth_is_found():
    rng = np.random.default_rng(0)
    xy = rng.random((300_000, 2))
    points = np.column_stack([xy, 0.0005 * rng.standard_normal(len(xy))])
    work = cloud_workload(points, held=7_200_000, depth=6, faces=40_000)
    assert 0 < work.poisson_points < len(points) and work.depth == 6
    cloud = Mesh(points)
    from publisher.config import ReconstructionSettings
    from publisher.stages.reconstruct import index_cloud

    settings = ReconstructionSettings(depth=9, threads=1)
    index = index_cloud(cloud, settings)
    roomy, none = plan_build(cloud, settings, 10**12, index)
    assert roomy.fits and none is None and roomy.workload.depth == 9
    assert roomy.workload.scan_bytes == held_bytes(cloud) == points.nbytes
    # a limit between the plans of depth 7 and depth 9: the largest depth that fits is proposed
    at = {d: estimate(cloud_workload(points, points.nbytes, d, roomy.workload.faces // 4 ** (9 - d)),
                      10**12).peak_bytes for d in (7, 8)}
    if at[7] == at[8] == roomy.peak_bytes:
        pytest.skip("the calibration does not grow with the workload")
    limit = (at[8] + roomy.peak_bytes) // 2 if at[8] < roomy.peak_bytes else roomy.peak_bytes - 1
    tight, smaller = plan_build(cloud, settings, limit, index)
    assert not tight.fits
    assert smaller is not None and smaller.fits and smaller.workload.depth < 9


def test_the_shipped_calibration_has_every_stage_of_a_build():
    calibration = load_calibration()
    assert {"ingest", "reconstruct", "lods", "deviation", "pdf", "html"} <= set(calibration.stages)
    for seconds, extra in calibration.stages.values():
        assert len(seconds) == len(extra) == 4 and min(seconds) >= 0 and min(extra) >= 0
    assert calibration.machine["cores"] >= 1


def test_the_memory_setting_reads_shares_and_sizes():
    assert LimitsSettings().memory_bytes(24 * 10**9) == 18 * 10**9
    assert LimitsSettings(memory="8GB").memory_bytes(1) == 8 * 10**9
    assert LimitsSettings(memory="2GiB").memory_bytes(1) == 2 * 2**30
    for bad in ("0%", "150%", "lots", "-1GB"):
        with pytest.raises(ValueError):
            LimitsSettings(memory=bad)


def test_notes_are_lines_and_json_events():
    lines, events = io.StringIO(), io.StringIO()
    LineDisplay(lines).note("plan: about 3 min", {"plan": {"seconds": 180}})
    JsonDisplay(events).note("plan: about 3 min", {"plan": {"seconds": 180}})
    assert lines.getvalue() == "publisher: plan: about 3 min\n"
    event = json.loads(events.getvalue())
    assert event["event"] == "note" and event["data"] == {"plan": {"seconds": 180}}


@pytest.mark.slow
def test_a_build_past_the_memory_limit_stops_before_reconstructing(tmp_path, small_column_ply, capsys):
    """One line naming the setting and what would fit, exit code 2, nothing written."""
    project = tmp_path / "publisher.toml"
    assert run(["init", str(small_column_ply), "-o", str(project), "--quiet"]) == 0
    text = project.read_text().replace('memory = "75%"', 'memory = "1MB"')
    project.write_text(text)
    capsys.readouterr()
    code = run(["build", str(project), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and not (tmp_path / "out").exists()
    message = [line for line in err.splitlines() if "limits.memory" in line]
    assert len(message) == 1 and "may use 1 MB" in message[0] and "Traceback" not in err
    assert "reconstruct: started" not in err


def test_a_file_too_large_to_read_is_refused_before_reading(tmp_path, small_column_ply):
    """The header's count is enough: one line naming the file, the setting and the points that fit."""
    from publisher.ingest.counts import declared_points
    from publisher.plan import check_reading

    points, record = declared_points(small_column_ply)
    assert points == 40_000 and record == 16  # float32 xyz and RGBA8
    check_reading([small_column_ply], limit=10**9)  # fits: nothing raised
    with pytest.raises(ConfigError) as caught:
        check_reading([small_column_ply], limit=1_000_000, machine=4 * 10**9)
    text = str(caught.value)
    assert "\n" not in text and str(small_column_ply) in text and "limits.memory" in text
    assert "declares 40,000 points" in text and "17,857 points would fit" in text
    assert declared_points(tmp_path / "missing.ply") is None
    (tmp_path / "x.obj").write_text("v 0 0 0\n")
    assert declared_points(tmp_path / "x.obj") is None


def test_a_textured_meshs_bytes_count_its_image_and_file():
    from publisher.model import Texture

    image = np.zeros((8, 16, 3), np.uint8)
    mesh = Mesh(np.zeros((3, 3)), faces=np.array([[0, 1, 2]], np.int32),
                uvs=np.zeros((1, 3, 2), np.float32), texture=Texture(image, encoded=b"x" * 10, mime="image/png"))
    plan = estimate(Workload(3, held_bytes(mesh), 0, 1, None), 10**9, 10**9, calibration=CAL)
    assert held_bytes(mesh) >= 3 * 3 * 8 + 12 + 24 + image.nbytes + 10 and plan.fits
