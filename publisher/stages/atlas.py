"""UV atlas of a level of detail with xatlas, tuned for dense scan meshes.

xatlas' defaults grow a few huge charts whose parametrisations then fail its validity checks and get
re-charted piece by piece: 20-40 s on a 65k-face LoD. Bounding the chart area (a fraction of the surface,
and about ``max_chart_faces`` faces' worth on dense meshes), skipping the chart-growing refinement
iterations and packing without brute force brings that to 1-5 s, with 1.5-2x more charts (a few percent
more seam vertices in the output).

The atlas is packed at a texel scale chosen so that the packed atlas fits the texture; the UVs are
then stretched to fill [0, 1], so chart gutters are at least ``padding`` texels wide in the final image.
"""

from __future__ import annotations

import math

import numpy as np
import xatlas

from ..errors import StageError
from ..model import Mesh, Texture

__all__ = ["unwrap"]

# Surface area per packed atlas area in the first texel-scale guess. Scan LoDs measured 0.36-0.45 with
# 4-texel gutters around ~1000 small charts; guessing low costs nothing (the UVs are stretched to fill
# the texture, widening the gutters), guessing high costs a second xatlas pass.
_FIRST_GUESS_UTILISATION = 0.3
_MAX_PASSES = 6


def _options(mesh: Mesh, max_chart_area_fraction: float, max_chart_faces: int | None,
             max_iterations: int, padding: int, texels_per_unit: float) -> tuple:
    area = float(mesh.face_areas().sum())
    fraction = max_chart_area_fraction
    if max_chart_faces:
        fraction = min(fraction, max_chart_faces / max(mesh.n_faces, 1))
    chart = xatlas.ChartOptions()
    chart.max_chart_area = area * fraction
    chart.max_iterations = int(max_iterations)
    pack = xatlas.PackOptions()
    pack.padding = int(padding)
    pack.bilinear = True  # one extra texel so bilinear lookups stay inside the chart
    pack.bruteForce = False
    pack.blockAlign = False
    pack.rotate_charts = True
    pack.resolution = 0  # one atlas of whatever size the texel scale gives; we rescale
    pack.texels_per_unit = float(texels_per_unit)
    return chart, pack


def unwrap(mesh: Mesh, *, resolution: int = 2048, padding: int = 4,
           max_chart_area_fraction: float = 0.01, max_chart_faces: int | None = 1000,
           max_iterations: int = 0, stats: dict | None = None) -> Mesh:
    """A UV atlas for ``mesh``: the same vertices, faces, colours and labels, with wedge UVs.

    mesh : a triangle mesh (n vertices, m faces)
    resolution : width and height in texels of the texture the atlas is made for
    padding : minimum gutter in texels around each chart in that texture
    max_chart_area_fraction : largest chart as a fraction of the total surface area
    max_chart_faces : also cap a chart at about this many faces' share of the area (dense meshes chart
        much faster with small charts); None for the area fraction alone
    max_iterations : xatlas chart-growing refinement iterations (0 is ~40 % faster, slightly more charts)
    stats : if given, filled with charts, utilisation, packed size and passes (JSON-ready)

    Returns a :class:`Mesh` with ``uvs`` (m, 3, 2) float32 in [0, 1] (v = 0 at the bottom of the image)
    and a placeholder 1x1 ``texture`` (the model requires one with UVs; :func:`bake` makes the real one).
    Vertex order is unchanged: xatlas' split vertices are turned back into per-face-corner UVs.
    """
    if mesh.n_faces == 0:
        raise StageError("cannot unwrap a point cloud (no faces)")
    area = float(mesh.face_areas().sum())
    if not area > 0:
        raise StageError("cannot unwrap a mesh of zero surface area")
    positions = np.ascontiguousarray(mesh.vertices - mesh.vertices.mean(axis=0), np.float32)
    indices = np.ascontiguousarray(mesh.faces, np.uint32)
    texels_per_unit = resolution * math.sqrt(_FIRST_GUESS_UTILISATION / area)
    tried: list[tuple[float, int]] = []  # (texels per unit, side) of every pass that packed too large
    for _ in range(_MAX_PASSES):
        chart, pack = _options(mesh, max_chart_area_fraction, max_chart_faces, max_iterations, padding,
                               texels_per_unit)
        atlas = xatlas.Atlas()
        atlas.add_mesh(positions, indices)
        atlas.generate(chart, pack)
        side = max(atlas.width, atlas.height)
        if side <= resolution:
            break
        # Packed larger than the texture; shrinking the UVs would thin the gutters below ``padding``,
        # so pack again at a smaller scale. The side grows about linearly with the scale, plus a
        # constant for the gutters: aim with the secant through the last two passes.
        tried.append((texels_per_unit, side))
        goal = 0.95 * resolution
        if len(tried) >= 2 and tried[-2][1] != tried[-1][1]:
            (t0, s0), (t1, s1) = tried[-2:]
            slope = (s1 - s0) / (t1 - t0)
            texels_per_unit = max(t1 - (s1 - goal) / slope, 0.3 * t1) if slope > 0 else 0.5 * t1
        else:
            texels_per_unit *= goal / side
    else:
        raise StageError(f"xatlas could not pack the atlas into {resolution} x {resolution} texels "
                         f"with {padding}-texel padding ({atlas.chart_count} charts); use a larger size")
    vmapping, new_faces, uv = atlas[0]
    # Wedge UVs: new_faces index the split vertices, in the same face order as the input.
    wedge = uv[new_faces]  # (m, 3, 2), already normalised by the atlas width and height
    original = vmapping[new_faces]
    if not np.array_equal(original, mesh.faces):
        raise StageError("xatlas reordered the faces or corners; cannot map UVs back")
    if stats is not None:
        stats.update(charts=int(atlas.chart_count), utilization=float(atlas.utilization),
                     atlas_size=[int(atlas.width), int(atlas.height)], passes=len(tried) + 1,
                     texels_per_unit=float(texels_per_unit), seam_vertices=int(len(vmapping) - mesh.n_vertices))
    return mesh.with_(uvs=wedge.astype(np.float32), texture=Texture(np.zeros((1, 1, 3), np.uint8)))
