"""The up-axis estimate: generated statues turned every way, the shared scans turned every way, the
file's hints, and what ``up_axis = "auto"`` resolves to."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from publisher.config import Project
from publisher.errors import PublisherWarning
from publisher.ingest import read_scan
from publisher.model import Mesh, Scan
from publisher.orientation import AXES, axis_rotations, estimate_up_axis, hint_cues, read_header_hints, resolve_up_axis
from publisher.render import up_vector
from tests.conftest import shared_scan

_DIRECTIONS = np.concatenate([np.eye(3), -np.eye(3)])


def turned(mesh: Mesh, r: np.ndarray) -> Mesh:
    return Mesh(vertices=mesh.vertices @ r.T, faces=mesh.faces,
                normals=None if mesh.normals is None else mesh.normals @ r.T)


def turned_axis(axis: str, r: np.ndarray) -> str:
    d = r @ _DIRECTIONS[AXES.index(axis)]
    k = int(np.argmax(np.abs(d)))
    return AXES[k if d[k] > 0 else k + 3]


def lathe(profile: list[tuple[float, float]], segments: int = 48, bottom_cap: bool = False) -> Mesh:
    """A surface of revolution about +z through (radius, height) points, bottom to top; the top is
    closed to a point, the bottom open unless ``bottom_cap``. Faces wind outwards."""
    radius, height = np.array(profile, float).T
    angle = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    rings = len(profile)
    # a slight lean and bulge so that no two axes are alike (a statue is not a column)
    x = radius[:, None] * np.cos(angle) * 1.2 + 0.15 * height[:, None]
    y = radius[:, None] * np.sin(angle)
    z = np.repeat(height[:, None], segments, 1)
    vertices = np.stack([x, y, z], -1).reshape(-1, 3)
    i = np.arange(rings * segments).reshape(rings, segments)
    j = np.roll(i, -1, axis=1)
    a, b, c, d = i[:-1].ravel(), j[:-1].ravel(), i[1:].ravel(), j[1:].ravel()
    faces = [np.stack([a, b, d], 1), np.stack([a, d, c], 1)]
    apex = len(vertices)
    vertices = np.vstack([vertices, [[0.15 * height[-1], 0, height[-1] + 0.1]]])
    faces.append(np.stack([i[-1], j[-1], np.full(segments, apex)], 1))
    if bottom_cap:
        centre = len(vertices)
        vertices = np.vstack([vertices, [[0.15 * height[0], 0, height[0]]]])
        faces.append(np.stack([j[0], i[0], np.full(segments, centre)], 1))
    return Mesh(vertices=vertices, faces=np.concatenate(faces).astype(np.int32))


# a plinth, a body narrowing to the shoulders, a head
STATUE = [(1.0, 0.0), (1.0, 0.15), (0.7, 0.2), (0.55, 0.5), (0.5, 1.2), (0.6, 1.6), (0.35, 1.75),
          (0.3, 2.0), (0.2, 2.2)]


@pytest.mark.parametrize("cap", [False, True], ids=["open underneath", "flat closed base"])
def test_generated_statue_every_way(cap):
    statue = lathe(STATUE, bottom_cap=cap)
    for r in axis_rotations():
        estimate = estimate_up_axis(turned(statue, r), "ply")
        assert estimate.axis == turned_axis("z", r), (r.tolist(), estimate)
        assert not estimate.fallback and estimate.confidence >= 0.5, estimate


def test_open_side_is_named():
    estimate = estimate_up_axis(lathe(STATUE), "ply")
    assert any("holes facing -z" in cue for cue in estimate.cues), estimate.cues


def sphere(n: int = 40) -> Mesh:
    """A closed UV sphere: no way is up."""
    theta, phi = np.meshgrid(np.linspace(0.05, np.pi - 0.05, n), np.linspace(0, 2 * np.pi, n, endpoint=False),
                             indexing="ij")
    vertices = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1).reshape(-1, 3)
    i = np.arange(n * n).reshape(n, n)
    j = np.roll(i, -1, axis=1)
    a, b, c, d = i[:-1].ravel(), j[:-1].ravel(), i[1:].ravel(), j[1:].ravel()
    faces = np.concatenate([np.stack([a, d, b], 1), np.stack([a, c, d], 1)]).astype(np.int32)
    return Mesh(vertices=vertices, faces=faces)


def test_unsure_keeps_the_format_convention():
    for fmt, convention in (("gltf", "y"), ("ply", "z"), ("obj", "y")):
        estimate = estimate_up_axis(sphere(), fmt)
        assert estimate.fallback and estimate.axis == convention, estimate


def test_header_comment_decides_when_the_shape_cannot(tmp_path):
    path = tmp_path / "ball.ply"
    path.write_text("ply\nformat ascii 1.0\ncomment exported by a scanner, up axis: -x\nelement vertex 0\n"
                    "property float x\nproperty float y\nproperty float z\nend_header\n")
    hints = read_header_hints(path)
    assert hints == ("exported by a scanner, up axis: -x",)
    estimate = estimate_up_axis(sphere(), "ply", hints)
    assert estimate.axis == "-x" and not estimate.fallback, estimate


@pytest.mark.parametrize("line, axis", [("up_axis z", "z"), ("up axis: -x", "-x"), ("UP=Y", "y"), ("Z-up", "z"),
                                        ("Y_UP", "y"), ("exported -z up", "-z"), ("made with setup x", None),
                                        ("TextureFile up.png", None)])
def test_header_phrases(line, axis):
    score, said = hint_cues(None, [line], georeferenced=False)
    assert (AXES[int(np.argmax(score))] if said else None) == axis, (line, score)


def _project(up_axis: str | None = None) -> Project:
    data = {"object": {"title": "t", "identifier": "t", "licence": "CC0-1.0"}, "inputs": [{"path": "s.ply"}]}
    if up_axis:
        data["up_axis"] = up_axis
    return Project.model_validate(data)


def test_resolve_auto():
    assert _project().up_axis == "auto"                      # the default
    statue = turned(lathe(STATUE), axis_rotations()[5])
    scan = Scan(mesh=statue, origin=np.zeros(3), sources=(), format="ply")
    assert resolve_up_axis(_project(), statue, scan).up_axis == turned_axis("z", axis_rotations()[5])
    assert resolve_up_axis(_project("-y"), statue, scan).up_axis == "-y"  # a fixed axis is kept


def test_resolve_unsure_warns_one_line():
    ball = sphere()
    scan = Scan(mesh=ball, origin=np.zeros(3), sources=(), format="gltf")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        project = resolve_up_axis(_project(), ball, scan)
    assert project.up_axis == "y"
    messages = [str(w.message) for w in caught if issubclass(w.category, PublisherWarning)]
    assert len(messages) == 1 and "\n" not in messages[0] and "kept the format's y" in messages[0], messages


# the shared scans' true up axes (benchmarks/deliverables.py SCANS; the church's cloud stands along +Y)
SHARED = [("ankylosaurus/ankylosaurus_mesh.ply", "z"), ("nefertiti/nefertiti-lowres.obj", "y"),
          ("demosthenes/demosthenes-low-res.obj", "y"), ("bali_mask/mask-gltf-2.0_separated-valid.gltf", "y"),
          ("church_pointcloud/pc.ply", "y")]


def test_shared_scans_every_way():
    """No confident wrong answer on any shared scan in any of the 24 rotations; >= 90 % hits overall."""
    hits = cases = 0
    for relative, up in SHARED:
        scan = read_scan(shared_scan(relative))
        for r in axis_rotations():
            estimate = estimate_up_axis(turned(scan.mesh, r), scan.format)
            truth = turned_axis(up, r)
            assert estimate.axis == truth or estimate.fallback, (relative, r.tolist(), estimate)
            hits += estimate.axis == truth
            cases += 1
    assert hits >= 0.9 * cases, f"{hits} of {cases}"


@pytest.mark.slow
def test_build_with_auto_records_the_estimated_axis(tmp_path):
    """``publisher build`` with no up_axis (auto): the page, views and manifest use the estimated axis."""
    import json

    from publisher.ingest import write_ply
    from tests.conftest import cli

    r = axis_rotations()[7]
    truth = turned_axis("z", r)
    scan = tmp_path / "statue.ply"
    scan.write_bytes(write_ply(turned(lathe(STATUE), r)))
    project = tmp_path / "publisher.toml"
    project.write_text(f'units = "m"\n[object]\ntitle = "Statue"\nidentifier = "statue"\nlicence = "CC0-1.0"\n'
                       f'[[inputs]]\npath = "{scan.name}"\n[pdf]\nenabled = false\n[texture]\nenabled = false\n'
                       '[[lods.levels]]\nratio = 0.5\n')
    result = cli("build", project, "-o", tmp_path / "out", "--json")
    assert result.code == 0, result.err
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert manifest["parameters"]["up_axis"] == truth != "z"
    page = (tmp_path / "out" / "statue.html").read_bytes().decode("latin-1")
    config = json.loads(page.split('id="hp-config">', 1)[1].split("</script>", 1)[0])
    assert config["up"] == up_vector(truth).tolist()


def test_init_writes_the_estimate_and_why(tmp_path):
    from publisher.ingest import write_ply
    from tests.conftest import cli

    r = axis_rotations()[13]
    scan = tmp_path / "statue.ply"
    scan.write_bytes(write_ply(turned(lathe(STATUE), r)))
    result = cli("init", scan, "-o", tmp_path / "publisher.toml")
    assert result.code == 0, result.err
    lines = (tmp_path / "publisher.toml").read_text().splitlines()
    at = lines.index(f'up_axis = "{turned_axis("z", r)}"')
    assert lines[at - 1].startswith("# Estimated from the scan:") and "confidence" in lines[at - 1]
    assert "holes facing" in lines[at - 1]
