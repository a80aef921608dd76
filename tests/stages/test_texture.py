"""Texture stage: xatlas unwrap, MeshLab bake, padding, read-back, on synthetic and real textured scans."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from publisher import meshlab
from publisher.config import TextureSettings
from publisher.model import Lod, Mesh, Texture
from publisher.pipeline import texture_lods
from publisher.stages.texture import (
    bake,
    colour_error,
    colour_samples,
    coverage,
    dilate,
    keeps_vertex_colour,
    rasterise,
    sample_image,
    sample_texture,
    texture_mesh,
    texture_size,
    unwrap,
)

BALI = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "bali_mask"
BALI_GLTF = BALI / "mask-gltf-2.0_separated-valid.gltf"


def pattern(points: np.ndarray) -> np.ndarray:
    """(n, 4) uint8 smooth colour bands as a function of position (what the bake must reproduce)."""
    p = points / np.abs(points).max()
    rgb = np.stack([0.5 + 0.45 * np.sin(3.0 * p[:, 2] * np.pi),
                    0.5 + 0.45 * np.cos(2.0 * np.arctan2(p[:, 1], p[:, 0])),
                    0.3 + 0.6 * (p[:, 2] - p[:, 2].min()) / np.ptp(p[:, 2])], axis=1)
    return np.concatenate([np.rint(rgb * 255), np.full((len(p), 1), 255)], axis=1).astype(np.uint8)


def column(n_theta: int = 160, n_z: int = 120) -> Mesh:
    """A closed-ish fluted column shell (grid of n_theta x n_z vertices), coloured by :func:`pattern`."""
    theta = np.linspace(0, 2 * np.pi, n_theta, endpoint=False)
    z = np.linspace(0.0, 3.0, n_z)
    t, zz = np.meshgrid(theta, z)
    r = 0.5 + 0.03 * np.cos(16 * t) + 0.05 * np.exp(-((zz - 0.2) / 0.15) ** 2)
    vertices = np.stack([r * np.cos(t), r * np.sin(t), zz], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_z - 1), np.arange(n_theta), indexing="ij")
    a = i * n_theta + j
    b = i * n_theta + (j + 1) % n_theta
    c, d = a + n_theta, b + n_theta
    faces = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    labels = (faces.min(axis=1) // n_theta > n_z // 2).astype(np.int32)  # two segments ride along
    return Mesh(vertices=vertices, faces=faces, colors=pattern(vertices), labels=labels)


def decimate(mesh: Mesh, faces: int) -> Mesh:
    ms = meshlab.meshset(mesh.with_(uvs=None, texture=None))
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=faces, preserveboundary=True,
                                                optimalplacement=True, autoclean=True)
    return meshlab.from_pymeshlab(ms.current_mesh())


@pytest.fixture(scope="module")
def full() -> Mesh:
    return column()


@pytest.fixture(scope="module")
def lod(full) -> Mesh:
    return decimate(full, 3000)


@pytest.fixture(scope="module")
def unwrapped(lod) -> Mesh:
    return unwrap(lod, resolution=512, padding=4)


def test_unwrap_keeps_vertices_faces_labels(lod, unwrapped):
    assert np.array_equal(unwrapped.vertices, lod.vertices) and np.array_equal(unwrapped.faces, lod.faces)
    assert np.array_equal(unwrapped.labels, lod.labels)
    assert unwrapped.uvs.shape == (lod.n_faces, 3, 2) and unwrapped.uvs.dtype == np.float32
    assert unwrapped.uvs.min() >= 0 and unwrapped.uvs.max() <= 1
    # the atlas fills the texture (stretched to [0, 1] on both axes)
    assert unwrapped.uvs[..., 0].max() > 0.97 and unwrapped.uvs[..., 1].max() > 0.97


def test_unwrap_reports_stats(lod):
    stats: dict = {}
    unwrap(lod, resolution=256, padding=2, stats=stats)
    assert stats["charts"] >= 1 and max(stats["atlas_size"]) <= 256 and stats["passes"] >= 1


def test_charts_do_not_overlap(unwrapped):
    # strict inside test: texels on an edge shared by two faces of one chart are not counted twice
    counts = coverage(unwrapped.uvs, 512, eps=-1e-6)
    assert (counts > 0).mean() > 0.05  # 170 tiny charts at 512 px: mostly gutter
    assert (counts > 1).sum() <= 1e-4 * (counts > 0).sum()


def test_charts_keep_padding_apart(unwrapped):
    """Texels of different charts are at least ``padding`` apart (xatlas gutters, then stretched)."""
    covered = coverage(unwrapped.uvs, 512) > 0
    charts, n = ndimage.label(covered, structure=np.ones((3, 3)))
    assert n > 1
    # grow every chart by 2 texels: grown charts still never touch a different chart
    grown = ndimage.grey_dilation(charts, footprint=np.ones((5, 5)))
    clash = covered & (grown != charts)
    assert clash.sum() <= 1e-3 * covered.sum()


def test_rasterise_and_coverage_agree(unwrapped):
    texel, face, bary = rasterise(unwrapped.uvs, 256)
    counts = np.bincount(texel, minlength=256 * 256).reshape(256, 256)
    assert np.array_equal(counts, coverage(unwrapped.uvs, 256))
    assert bary.min() > -1e-4 and np.allclose(bary.sum(axis=1), 1, atol=1e-5)
    # the texel centre is the barycentric combination of the face's UVs
    uv = np.einsum("kj,kjc->kc", bary, unwrapped.uvs[face])
    centre = np.stack([(texel % 256 + 0.5) / 256, 1 - (texel // 256 + 0.5) / 256], axis=1)
    assert np.abs(uv - centre).max() < 1e-4


def test_bake_vertex_colour_matches_source(full, lod, unwrapped):
    texture = bake(unwrapped, full, size=512, padding=4)
    assert texture.image.shape == (512, 512, 3) and texture.image.dtype == np.uint8 and texture.encoded is None
    baked = unwrapped.with_(texture=texture)
    error = colour_error(baked, pattern(lod.vertices))
    assert error < 8, error


def test_bake_from_point_cloud(full, lod, unwrapped):
    cloud = Mesh(vertices=full.vertices, colors=full.colors)
    baked = unwrapped.with_(texture=bake(unwrapped, cloud, size=512, padding=4))
    assert colour_error(baked, pattern(lod.vertices)) < 8


def test_a_large_bake_runs_in_a_child_process_with_the_same_texels(full, unwrapped, monkeypatch):
    """Past ISOLATED_VERTICES the bake is interruptible (a child process) and gives the same image."""
    import publisher.stages.bake as bake_module
    from publisher.child import run_in_child

    here = bake(unwrapped, full, size=256, padding=4).image
    calls = []
    monkeypatch.setattr(bake_module, "ISOLATED_VERTICES", 0)
    monkeypatch.setattr(bake_module, "run_in_child", lambda *a, **k: calls.append(k["what"]) or run_in_child(*a, **k))
    there = bake(unwrapped, full, size=256, padding=4).image
    assert calls == ["texture bake"] and np.array_equal(here, there)


def test_padding_fills_texels_around_charts(full, unwrapped):
    covered = coverage(unwrapped.uvs, 512) > 0
    distance, (rows, cols) = ndimage.distance_transform_edt(~covered, return_indices=True)
    ring = (distance > 0) & (distance <= 3)
    padded = bake(unwrapped, full, size=512, padding=4).image.astype(int)
    bare = bake(unwrapped, full, size=512, padding=0).image.astype(int)
    nearest = padded[rows, cols]
    # with padding, texels next to a chart carry that chart's border colour ...
    assert np.abs(padded[ring] - nearest[ring]).mean() < 6
    # ... without it they hold the flat background (the charts' mean colour)
    assert np.abs(bare[ring] - nearest[ring]).mean() > 2 * np.abs(padded[ring] - nearest[ring]).mean()
    far = distance > 6
    assert (np.ptp(padded[far], axis=0) == 0).all()  # one flat fill colour away from the charts


RULE = {"texels_per_sample": 8.0, "texels_per_face": (8.0, 256.0), "smallest": 256, "largest": 2048}


@pytest.mark.parametrize("samples", [2_000, 35_000, 1_500_000])
def test_texture_size_follows_faces_and_source(samples):
    faces = [300_000, 100_000, 20_000, 5_000, 1_000, 200, 20]
    sizes = [texture_size(f, samples, **RULE) for f in faces]
    assert all(s & (s - 1) == 0 and 256 <= s <= 2048 for s in sizes), sizes
    assert sizes == sorted(sizes, reverse=True), sizes  # fewer faces never get a larger texture
    for f, s in zip(faces, sizes):
        if 256 < s < 2048:  # not clamped: within the band, up to the power-of-two rounding (sqrt 2 per edge)
            assert 8 / 2 <= s * s / f <= 256 * 2, (f, s)
            assert s * s <= 2 * max(8 * samples, 8 * f), (f, s)  # no more than the source holds
    assert sizes[0] > sizes[-1] or samples < 10_000


def test_texture_size_stops_at_the_source_resolution():
    # a level of many faces from a source of few colour values gets what the source holds, not more
    assert texture_size(200_000, 8_000, **RULE) < texture_size(200_000, 500_000, **RULE)
    assert texture_size(200_000, 8_000, **{**RULE, "texels_per_face": (0.1, 256.0)}) == 256


def test_colour_samples_counts_vertices_or_covered_texels(full):
    assert colour_samples(full) == full.n_vertices
    plane = textured_plane()  # planar UVs over the whole image
    assert 0.95 * 256 * 256 <= colour_samples(plane) <= 256 * 256
    assert keeps_vertex_colour(500, 1000, 0.2) and not keeps_vertex_colour(100, 1000, 0.2)


def test_texture_lods_sizes_each_level(full):
    levels = [Lod("full", full, "original")]
    for faces in (12_000, 2_000, 300):
        levels.append(Lod(f"f{faces}", decimate(full, faces), "quadric"))
    settings = TextureSettings(size=1024, min_size=64, texels_per_sample=4.0, vertex_colour_share=0.3)
    out = texture_lods(levels, full, settings)
    assert out[0].mesh is full  # the full level keeps its own colour
    # f12000 holds more than 30 % of the source's colour values: per-vertex colour, no texture
    assert out[1].mesh.texture is None and out[1].mesh.colors is not None
    sizes = [lod.mesh.texture.size[0] for lod in out[2:]]
    assert sizes == [lod.parameters["texture_size"] for lod in out[2:]]
    assert sizes[0] >= sizes[1] and sizes[1] < 1024, sizes  # the smallest level is not baked at the cap
    samples = colour_samples(full)
    for lod, size in zip(out[2:], sizes):
        rule = texture_size(lod.mesh.n_faces, samples, texels_per_sample=4.0, texels_per_face=(8.0, 256.0),
                            smallest=64, largest=1024)
        assert size in (rule, 2 * rule, 4 * rule), (size, rule)  # doubled when the atlas did not fit
        assert colour_error(lod.mesh, pattern(lod.mesh.vertices)) < 12


def test_dilate_grows_by_padding_rings():
    image = np.zeros((20, 20, 3), np.uint8)
    covered = np.zeros((20, 20), bool)
    covered[8:12, 8:12] = True
    image[covered] = (200, 100, 50)
    out = dilate(image, covered, 3, fill=np.array([1, 2, 3], np.uint8))
    assert (out[5:15, 5:15] == (200, 100, 50)).all()
    assert (out[4] == (1, 2, 3)).all() and (out[:, 15] == (1, 2, 3)).all()
    assert (out[covered] == image[covered]).all()


def test_sample_texture_reads_known_colours():
    image = np.zeros((4, 4, 3), np.uint8)
    image[0, :] = (255, 0, 0)  # top row: v near 1
    image[3, :] = (0, 0, 255)  # bottom row: v near 0
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    top = np.array([[[0.125, 0.875]] * 3], np.float32)
    mesh = Mesh(vertices=vertices, faces=[[0, 1, 2]], uvs=top, texture=Texture(image))
    assert (sample_texture(mesh) == (255, 0, 0, 255)).all()
    bottom = mesh.with_(uvs=np.full((1, 3, 2), 0.125, np.float32))
    assert (sample_texture(bottom) == (0, 0, 255, 255)).all()
    # a vertex's wedges are averaged
    split = mesh.with_(uvs=np.array([[[0.125, 0.875], [0.125, 0.125], [0.5, 0.875]]], np.float32))
    assert tuple(sample_texture(split)[1]) == (0, 0, 255, 255)
    assert sample_image(image, np.array([[0.5, 0.5]])).shape == (1, 3)


def textured_plane(n: int = 80) -> Mesh:
    """A wavy textured sheet: planar UVs u = x, v = y over a 256 px image of stripes and a gradient."""
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    z = 0.05 * np.sin(6 * x) * np.cos(5 * y)
    vertices = np.stack([x, y, z], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = i * n + j
    faces = np.concatenate([np.stack([a, a + 1, a + n + 1], -1).reshape(-1, 3),
                            np.stack([a, a + n + 1, a + n], -1).reshape(-1, 3)])
    row, col = np.mgrid[0:256, 0:256]
    image = np.stack([(col * 255 // 255), 128 + 100 * np.sin(row / 20.0), (row + col) // 2], -1)
    uvs = vertices[faces][..., :2].astype(np.float32)
    return Mesh(vertices=vertices, faces=faces, uvs=uvs, texture=Texture(image.astype(np.uint8)))


@pytest.mark.parametrize("encoding", [None, "JPEG", "PNG"])
def test_textured_source_survives_decimation(encoding):
    source = textured_plane()
    if encoding:  # a texture that keeps its file bytes (as ingest gives it) is baked the same way
        import io

        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(source.texture.image).save(buffer, format=encoding, quality=95)
        source = source.with_(texture=Texture(source.texture.image, buffer.getvalue(),
                                              f"image/{encoding.lower()}"))
    lod = decimate(source, 1500)
    baked = texture_mesh(lod, source, size=512, padding=4)
    assert baked.texture.image.shape == (512, 512, 3)
    # the source colour at each LoD vertex: its texture at the planar UV (x, y)
    expected = sample_image(source.texture.image, lod.vertices[:, :2])
    sampled = sample_texture(baked)[:, :3].astype(float)
    error = np.abs(sampled - expected).mean()
    assert error < 8, error


def _read_bali() -> Mesh:
    """The mask as ingest reads it: welded at UV seams, its JPEG bytes kept in the texture."""
    from publisher.ingest import read_scan

    mesh = read_scan(BALI_GLTF).mesh
    assert mesh.texture.mime == "image/jpeg" and mesh.texture.encoded
    return mesh


def _source_colour_at(source: Mesh, points: np.ndarray, samples: int = 1_500_000) -> np.ndarray:
    """(k, 3) float: the source texture at (nearly) the closest point of its surface to each point.

    The source surface is sampled densely (area-weighted, fixed seed) and each point takes the texture
    colour of its nearest sample: an independent check of MeshLab's closest-point lookup.
    """
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(7)
    area = source.face_areas()
    face = rng.choice(source.n_faces, samples, p=area / area.sum())
    r1, r2 = np.sqrt(rng.random(samples)), rng.random(samples)
    bary = np.stack([1 - r1, r1 * (1 - r2), r1 * r2], axis=1)
    xyz = np.einsum("kj,kjc->kc", bary, source.vertices[source.faces[face]])
    uv = np.einsum("kj,kjc->kc", bary, source.uvs[face].astype(np.float64))
    nearest = cKDTree(xyz).query(points)[1]
    return sample_image(source.texture.image, uv[nearest])


@pytest.mark.shared_data
@pytest.mark.skipif(not BALI_GLTF.exists(), reason="../shared/data/bali_mask is absent (real scans not here)")
@pytest.mark.slow
def test_bali_mask_texture_survives_decimation():
    source = _read_bali()
    lod = decimate(source, 10000)
    baked = texture_mesh(lod, source, size=2048, padding=4)
    expected = _source_colour_at(source, lod.vertices)
    sampled = sample_texture(baked)[:, :3].astype(float)
    error = np.abs(sampled - expected).mean()
    assert error < 8, error
    # the mask's painted colours (red, green, ochre) are still there, not a grey average
    assert sampled.std(axis=0).min() > 20


def test_a_point_cloud_is_baked_without_meshlab_to_the_texels_meshlab_gives(full, unwrapped, monkeypatch):
    """A cloud's bake takes each texel's nearest point through a k-d tree, not a MeshLab copy of the
    cloud (a survey-size one held 15.88 GiB in the bake): the same colours as MeshLab's transfer."""
    import publisher.stages.bake as bake_module
    from publisher.stages.bake import coverage

    cloud = Mesh(vertices=full.vertices, colors=full.colors)
    meshlab_image = bake_module._meshlab_bake(unwrapped, cloud, 256, 0.02)

    def refused(*args, **kwargs):
        raise AssertionError("a point cloud went to MeshLab")

    monkeypatch.setattr(bake_module, "_meshlab_bake", refused)
    ours = bake(unwrapped, cloud, size=256, padding=0).image
    covered = coverage(unwrapped.uvs, 256, 256) > 0
    same = np.all(ours[covered].astype(int) == meshlab_image[covered].astype(int), axis=1)
    assert same.mean() > 0.99, same.mean()  # 99.8 %: texels on a chart edge may pick another face
