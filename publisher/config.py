"""The project file ``publisher.toml``: a pydantic schema with one docstring per option.

``load_project(path)`` reads and validates it; every problem becomes a :class:`ConfigError` naming the
file and the dotted field (``reconstruct.depth``, ``lods.levels.2.ratio``). Paths in the file are
relative to the file's folder. Unknown keys are errors, so a typo never silently falls back to a default.
"""

from __future__ import annotations

import os
import re
import tomllib
from datetime import date
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .errors import ConfigError

__all__ = [
    "Acquisition",
    "ObjectMetadata",
    "InputFile",
    "Reconstruction",
    "LodLevel",
    "Lods",
    "TextureSettings",
    "HtmlSettings",
    "PdfSettings",
    "Outputs",
    "Budget",
    "parse_size",
    "SegmentSpec",
    "Segmentation",
    "LinkSpec",
    "Rule",
    "Project",
    "load_project",
    "project_from_dict",
    "DEFAULT_RATIOS",
]

DEFAULT_RATIOS = (0.75, 0.50, 0.25, 0.10, 0.01)
"""The paper's decimation levels (Table 1): 75, 50, 25, 10 and 1 % of the full mesh's faces."""

_SPDX_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9.+-]*( (AND|OR|WITH) [A-Za-z0-9][A-Za-z0-9.+-]*)*$")
_RIGHTS_URI = re.compile(
    r"^https?://(rightsstatements\.org/vocab/[A-Za-z-]+/1\.0/?|creativecommons\.org/[a-z/.0-9-]+)$"
)
_SLUG = re.compile(r"^[a-z0-9][a-z0-9_-]*$")


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)


class Acquisition(_Section):
    """How the scan was made (shown in the report's provenance section)."""

    method: str = ""
    """Acquisition method, e.g. "photogrammetry", "terrestrial laser scanning", "structured light"."""
    instrument: str = ""
    """Camera or scanner make and model."""
    software: str = ""
    """Software that produced the input (e.g. "Agisoft Metashape 2.1", "CloudCompare 2.13")."""
    date: str = ""
    """Date of the survey, ISO 8601 (YYYY, YYYY-MM or YYYY-MM-DD)."""
    operator: str = ""
    """Who carried out the survey."""
    notes: str = ""
    """Free text: ground sampling distance, number of images, registration error, ..."""

    @field_validator("date")
    @classmethod
    def _iso_date(cls, value: str) -> str:
        return _check_iso_date(value)


def _repeated(names: list[str]) -> list[str]:
    """The names that occur more than once, sorted."""
    return sorted({name for name in names if names.count(name) > 1})


def _check_power_of_two(value: int) -> int:
    if value & (value - 1):
        raise ValueError("must be a power of two (256, 512, 1024, 2048, 4096, ...)")
    return value


def _check_iso_date(value: str) -> str:
    if value and not re.fullmatch(r"\d{4}(-\d{2}(-\d{2})?)?", value):
        raise ValueError("must be an ISO 8601 date: YYYY, YYYY-MM or YYYY-MM-DD")
    if value and len(value) == 10:
        date.fromisoformat(value)
    return value


class ObjectMetadata(_Section):
    """The heritage object: what every deliverable names on its title page and in its metadata."""

    title: str = Field(min_length=1)
    """Title of the object, e.g. "Doric column, east portico"."""
    identifier: str = Field(min_length=1, pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
    """Stable inventory identifier; also the base name of output files (letters, digits, . _ -)."""
    institution: str = ""
    """Institution that holds the object or publishes the model."""
    creators: tuple[str, ...] = ()
    """People or bodies who made the model."""
    date: str = ""
    """Date of the model (ISO 8601: YYYY, YYYY-MM or YYYY-MM-DD)."""
    description: str = ""
    """A paragraph describing the object."""
    licence: str = Field(min_length=1)
    """An SPDX licence id ("CC-BY-4.0", "CC0-1.0") or a rights statement URI
    (https://rightsstatements.org/vocab/InC/1.0/)."""
    attribution: str = ""
    """The credit line required by the licence, shown wherever the model is shown."""
    acquisition: Acquisition = Acquisition()
    """Acquisition notes."""

    @field_validator("licence")
    @classmethod
    def _licence(cls, value: str) -> str:
        if value.startswith(("http://", "https://")):
            if not _RIGHTS_URI.match(value):
                raise ValueError(
                    "a licence URI must be a rightsstatements.org or creativecommons.org address"
                )
        elif not _SPDX_ID.match(value):
            raise ValueError("must be an SPDX licence id such as CC-BY-4.0, or a rights statement URI")
        return value

    @field_validator("date")
    @classmethod
    def _iso_date(cls, value: str) -> str:
        return _check_iso_date(value)


class InputFile(_Section):
    """One input scan file (PLY, OBJ, glTF/GLB, LAS/LAZ, E57, XYZ/PTS)."""

    path: Path
    """Path to the file, relative to the project file."""


class Reconstruction(_Section):
    """Point cloud to surface: normals, screened Poisson, trimming of invented surface, colour transfer.

    Skipped when the input is already a mesh (unless ``points_from_mesh`` is set)."""

    points_from_mesh: bool = False
    """Treat a mesh input's vertices as a point cloud and reconstruct anyway."""
    normals: Literal["auto", "compute", "keep"] = "auto"
    """"keep" uses the input's normals, "compute" always estimates them, "auto" keeps them when present."""
    normal_neighbours: int = Field(10, ge=3, le=200)
    """Neighbourhood size (points) for normal estimation."""
    normal_smoothing: int = Field(0, ge=0, le=20)
    """Smoothing iterations of the estimated normals."""
    depth: int | Literal["auto"] = "auto"
    """Octree depth of screened Poisson (the paper compares 8 to 14). "auto" (default) follows the point
    density: about two faces per input point, 8 to 14. Deeper: more faces and time, no more detail."""
    full_depth: int = Field(5, ge=2, le=12)
    """Depth up to which the octree is complete."""
    samples_per_node: float = Field(1.5, gt=0, le=50)
    """Minimum number of points per octree node; raise it for noisy clouds."""
    point_weight: float = Field(4.0, ge=0, le=100)
    """Screening weight: how strongly the surface is pulled to the points (0 = plain Poisson)."""
    trim: bool = True
    """Remove the surface Poisson invents where there were no points."""
    trim_spacing_factor: float = Field(4.0, gt=0, le=100)
    """Faces with a vertex farther from its nearest input point than this many local point spacings
    (mean distance to 6 neighbours, clipped to 1-3 times the median) are removed."""
    trim_max_fraction: float = Field(0.01, gt=0, le=0.5)
    """Upper bound of the trim distance as a fraction of the bounding-box diagonal."""
    min_component_fraction: float = Field(0.005, ge=0, le=0.5)
    """After trimming, connected pieces with fewer than this fraction of the faces are removed."""
    min_points: int = Field(100, ge=4)
    """A cloud with fewer points is refused as input."""
    threads: int = Field(default_factory=lambda: os.cpu_count() or 1, ge=1, le=256)
    """Threads for Poisson (default: every core). The surface is the same for any count; fewer threads
    leave cores to other work."""

    @field_validator("depth", mode="wrap")
    @classmethod
    def _depth(cls, value, handler):
        if value != "auto" and (isinstance(value, bool) or not isinstance(value, int) or not 5 <= value <= 16):
            raise ValueError('an octree depth from 5 to 16, or "auto"')
        return value

    @model_validator(mode="after")
    def _depths(self) -> "Reconstruction":
        if self.depth != "auto" and self.full_depth > self.depth:
            raise ValueError("full_depth: must not exceed depth")
        return self


class LodLevel(_Section):
    """One level of detail: a share of the full mesh's faces, or a face count."""

    name: str | None = Field(None, pattern=_SLUG.pattern)
    """ASCII name used in file names; defaults to "d75" for ratio 0.75, "f20000" for 20000 faces."""
    ratio: float | None = Field(None, gt=0, lt=1)
    """Target share of the full mesh's faces (0.25 = 25 %)."""
    faces: int | None = Field(None, ge=4)
    """Target face count."""
    method: Literal["quadric", "remesh"] = "quadric"
    """"quadric": quadric edge collapse; "remesh": resample the surface, then re-transfer colour."""

    @model_validator(mode="after")
    def _one_target(self) -> "LodLevel":
        if (self.ratio is None) == (self.faces is None):
            raise ValueError("give exactly one of ratio or faces")
        return self

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        prefix = "r" if self.method == "remesh" else "d"
        if self.ratio is not None:
            return f"{prefix}{self.ratio * 100:g}".replace(".", "p")
        return f"{prefix}f{self.faces}"


class Lods(_Section):
    """Levels of detail made from the full-resolution mesh."""

    levels: tuple[LodLevel, ...] = tuple(LodLevel(ratio=r) for r in DEFAULT_RATIOS)
    """The levels, largest first (default: 75, 50, 25, 10 and 1 % by quadric edge collapse)."""
    cascade: bool = True
    """Decimate each level from the previous one (faster) instead of from the full mesh."""
    preserve_boundary: bool = True
    """Keep open borders of the surface in place while decimating."""
    boundary_weight: float = Field(1.0, gt=0, le=1000)
    """How strongly borders are kept (MeshLab's boundary weight)."""
    quality_threshold: float = Field(0.3, ge=0, le=1)
    """Penalise collapses that create thin triangles (0..1)."""
    preserve_normals: bool = True
    """Refuse collapses that flip face normals."""
    planar_quadric: bool = True
    """Add planar quadrics: better triangles on flat areas."""
    recolour: bool = True
    """Re-transfer vertex colour from the full-resolution mesh after decimation (always on for remesh)."""
    remesh_algorithm: Literal["uniform", "marching_cubes"] = "uniform"
    """Remesh levels: "uniform" volumetric resampling of the surface, or "marching_cubes" on an APSS
    implicit surface."""

    @field_validator("levels")
    @classmethod
    def _unique_names(cls, levels: tuple[LodLevel, ...]) -> tuple[LodLevel, ...]:
        names = [level.label for level in levels]
        dupes = _repeated(names)
        if dupes:
            raise ValueError(f"level names must be unique; repeated: {', '.join(dupes)}")
        if "full" in names:
            raise ValueError('"full" is reserved for the full-resolution mesh')
        return levels


class TextureSettings(_Section):
    """UV atlas and colour baked from the full-resolution source (the paper's section 3.4)."""

    enabled: bool = True
    """Bake a texture for each level; when off, levels keep per-vertex colour."""
    size: Annotated[int, Field(ge=64, le=16384)] = 2048
    """Texture width and height in pixels (a power of two is the safe choice)."""
    padding: int = Field(4, ge=0, le=64)
    """Texels each chart is grown by, so seams do not bleed."""
    max_faces: int = Field(300_000, ge=1)
    """Levels with more faces keep per-vertex colour (their vertices are dense enough)."""
    max_chart_area_fraction: float = Field(0.01, gt=0, le=1)
    """Largest chart as a fraction of the surface area (xatlas' default makes a few huge, slow charts)."""

    _power_of_two = field_validator("size")(lambda cls, value: _check_power_of_two(value))


class HtmlSettings(_Section):
    """The offline WebGL deliverable: OUT/html/ (folder), OUT/<id>.html (single file), OUT/<id>-email.zip."""

    enabled: bool = True
    """Write the HTML deliverables."""
    lods: tuple[str, ...] | Literal["auto"] = "auto"
    """Level names the viewer carries, or "auto": the levels up to ``max_faces``, at most ``max_levels``."""
    max_faces: int = Field(500_000, ge=100)
    """With lods = "auto": the largest level (faces) the page carries."""
    max_levels: int = Field(3, ge=1, le=8)
    """With lods = "auto": how many levels the page carries (the viewer switches between them); they are
    spread evenly in face count on a logarithmic scale, e.g. full, d10 and d1."""
    texture_size: int = Field(2048, ge=64, le=8192)
    """Largest texture edge in the page, in pixels (textures are downscaled to fit)."""
    texture_quality: int = Field(85, ge=10, le=100)
    """JPEG quality of the page's textures."""
    position_bits: int = Field(14, ge=8, le=16)
    """Quantisation of positions along the longest edge of the model (14 bits, as gltfpack: 0.6 mm steps
    on a 10 m facade, 0.03 mm on a 50 cm bust; 16 bits: four times finer, about 10 % more data)."""
    uv_bits: int = Field(12, ge=8, le=16)
    """Quantisation of texture coordinates (12 bits: 1 step per texel of a 4096 px texture)."""
    codec: Literal["meshopt", "draco", "auto"] = "meshopt"
    """Geometry compression of the page's levels: "meshopt" (KHR_meshopt_compression; its decoder is
    inside the viewer), "draco" (KHR_draco_mesh_compression; the page then also carries Draco's decoder,
    about 85 KB), or "auto": whichever makes the smaller single file, decoder included. Default meshopt
    because of opening speed: in headless Chromium a 400k-face level decodes in 15 ms with meshopt and
    250-450 ms with Draco, normals not counted (the target is 50 ms), while Draco makes pages 1-30 %
    smaller on the shared scans (column 2.13 -> 1.50 MB, 20 % -> 14 % of the PLY, normals computed) and
    larger on small ones (the decoder). Choose "auto" or "draco" when the file size matters more than
    opening speed (an e-mail budget)."""
    normals: Literal["computed", "stored"] = "computed"
    """Vertex normals of the page's levels. "computed": left out of the data (17-21 % of a level's
    geometry on the shared scans); the viewer computes them after decoding with the formula of the
    stored ones (area-weighted face normals summed per vertex) over the whole level, so vertices of
    different segments or UV charts on the same grid point share one normal and borders and seams shade
    continuously (vertices kept apart on purpose at one point, hard edges, are drawn smooth). It costs
    decode time (a small WebAssembly module does the sums): the column's 400k-face level decodes in
    32 ms in headless Chromium on a busy 2-core machine, 14.5 ms of it the normals (17 ms with stored
    normals on a quiet one). "stored": the scan's own normals are
    carried (8-bit octahedral), or the computed ones when it has none: the choice when opening speed
    matters more than size."""
    watermark: str = ""
    """Optional text drawn over the model (e.g. "Preview - not for publication")."""
    compress_payload: bool = True
    """Gzip each level's model data, and the single file's viewer script, and write the gzip bytes
    almost raw in the single file's blocks (a windows-1252 page; unpacked with DecompressionStream);
    off: plain base64 and an inline viewer, for debugging."""

    _power_of_two = field_validator("texture_size")(lambda cls, value: _check_power_of_two(value))


class PdfSettings(_Section):
    """The 3D PDF report: OUT/<id>.pdf, with the model's segments as parts of the model tree."""

    enabled: bool = True
    """Write the PDF report."""
    engine: Literal["auto", "latex", "native"] = "auto"
    """"latex": media9 compiled by lualatex or pdflatex (never with shell escape); "native": pages drawn
    by reportlab, 3D objects added by pikepdf (no TeX needed); "auto": latex when a TeX engine with
    media9 is installed, native otherwise."""
    tex_engine: Literal["auto", "lualatex", "pdflatex"] = "auto"
    """The TeX program of the latex engine; "auto" prefers lualatex (Unicode fonts: Greek and more),
    else pdflatex (Latin scripts only; other characters are replaced by a visible placeholder)."""
    tex_timeout: float = Field(120.0, gt=0, le=3600)
    """Seconds one TeX run may take before the build fails."""
    lod: str = "auto"
    """The level embedded in the PDF: a level name ("d25", "full"), or "auto": the largest level whose
    U3D stream (after Flate compression) stays under ``max_u3d_bytes``."""
    max_u3d_bytes: int = Field(10_000_000, ge=1_000)
    """With lod = "auto": the size cap of the compressed U3D stream, in bytes (10 MB keeps the report
    under common e-mail attachment limits)."""
    normals: bool = False
    """Store per-vertex normals in the U3D; off by default: viewers recompute them from the faces
    (with the file's crease parameters) and normals cost about a third of the stream."""
    position_step: float | Literal["auto", "off"] = "auto"
    """Snap positions to a grid of this step (scan units), rounded down to a power of two so the
    values stay exact in F32 and compress well; progressive meshes are coded on this grid. "auto":
    1/2^14 of the bounding-box diagonal rounded down (at most 0.18 mm on a 3 m column, 0.04 mm on a
    65 cm bust): three to six times finer than MeshLab's U3D export (its quality 500 is about
    1/2^12.7 of the diagonal) and under 1/40 of the median edge of the shared scans; "off": keep the
    float32 positions (base meshes only)."""
    colour_bits: int = Field(6, ge=1, le=8)
    """Bits kept per colour channel of vertex colours (6: 64 levels, invisible on scan colour; 8:
    exact); fewer bits mean a smaller palette, so shorter colour indices."""
    mesh_encoding: Literal["progressive", "base"] = "progressive"
    """How each segment's mesh is coded in the U3D: "progressive" (what Acrobat's and MeshLab's own
    exporters write: a small base mesh plus one vertex split per vertex, positions quantised to
    ``position_step`` and texture coordinates to 2^-14, coded as differences along the surface with
    the colours: two to four times smaller) for every mesh without stored normals; "base": every mesh
    as one base mesh (plain float32 values), split into sub-models (``split_models``). Progressive
    needs a position_step other than "off"."""
    split_models: bool = True
    """Cut each segment written as a base mesh into sub-models of fewer than 16,383 vertices under a
    group node named by the segment id, so every face index is arithmetic-coded in a small static
    context (the standard writes larger index arrays as plain 32-bit values). Views hide or show the
    group and all its sub-models together."""
    piece_vertices: int = Field(4096, ge=64, le=0x3FFE)
    """With split_models: the most vertices one sub-model holds; each face index then costs
    log2(piece_vertices) bits (12 for 4096), while smaller pieces repeat more vertices on their cuts."""
    texture: bool = True
    """Embed the level's texture when it has one (else, or when off, vertex colours are used)."""
    texture_size: int = Field(2048, ge=64, le=8192)
    """Largest texture edge embedded in the U3D, in pixels (downscaled to fit; a power of two)."""
    texture_quality: int = Field(85, ge=10, le=100)
    """JPEG quality of the embedded texture."""
    poster_size: tuple[int, int] = (1600, 1200)
    """Width and height in pixels of the poster: the rendered picture every non-Adobe viewer and every
    printout shows in place of the 3D model."""
    background: tuple[int, int, int] = (255, 255, 255)
    """Background colour (0-255 RGB) of the 3D view and the poster."""
    lighting: Literal["CAD", "HeadLamp", "White", "Day", "Night", "Hard", "Primary", "Blue", "Red",
                      "Cube", "Artwork"] = "CAD"
    """Lighting scheme of the 3D view."""
    ghost_opacity: float = Field(0.15, ge=0, le=1)
    """Opacity of the other segments in a segment's "ghost the others" view."""
    html_location: str = ""
    """Where readers find the HTML bundle (a URL or a path on the delivery medium), named on the
    "how to view in 3D" page; empty: "html/index.html and <id>.html beside this PDF"."""
    allow_printing: bool = True
    """With an owner password: whether readers may print."""
    allow_copying: bool = False
    """With an owner password: whether readers may copy text and images."""
    allow_changes: bool = False
    """With an owner password: whether readers may modify, annotate or fill in the document."""
    owner_password: str = ""
    """Encrypt the PDF (AES-256) with these permissions; empty: no encryption, no restrictions."""

    _power_of_two = field_validator("texture_size")(lambda cls, value: _check_power_of_two(value))

    @field_validator("lod")
    @classmethod
    def _lod_name(cls, value: str) -> str:
        if value not in ("auto", "full") and not _SLUG.match(value):
            raise ValueError('must be "auto" or a level name')
        return value

    @field_validator("position_step")
    @classmethod
    def _step(cls, value):
        if isinstance(value, float) and not value > 0:
            raise ValueError('must be a positive number, "auto" or "off"')
        return value

    @field_validator("poster_size")
    @classmethod
    def _poster(cls, value: tuple[int, int]) -> tuple[int, int]:
        if not all(64 <= v <= 8192 for v in value):
            raise ValueError("each side must be 64 to 8192 pixels")
        return value

    @field_validator("background")
    @classmethod
    def _rgb(cls, value: tuple[int, int, int]) -> tuple[int, int, int]:
        if not all(0 <= v <= 255 for v in value):
            raise ValueError("each channel must be 0 to 255")
        return value


Vector = tuple[float, float, float]


class HalfSpaceRule(_Section):
    """Faces on the side of a plane that ``normal`` points to; crossing faces are cut on the plane."""

    kind: Literal["halfspace"]
    point: Vector
    """A point of the plane (scan coordinates)."""
    normal: Vector
    """The plane's normal, pointing into the selected side."""


class BandRule(_Section):
    """Faces between two heights along an axis; crossing faces are cut on both planes."""

    kind: Literal["band"]
    axis: Literal["x", "y", "z"] = "z"
    """The axis the heights are measured along (usually the up axis)."""
    min: float = float("-inf")
    """Lower height (scan units); omit for no lower bound."""
    max: float = float("inf")
    """Upper height (scan units); omit for no upper bound."""

    @model_validator(mode="after")
    def _ordered(self) -> "BandRule":
        if not self.min < self.max:
            raise ValueError("min must be below max")
        return self


class PlaneRule(_Section):
    """Faces whose centre lies within ``thickness / 2`` of a plane and whose normal is within
    ``max_angle`` of the plane's (a wall, a floor)."""

    kind: Literal["plane"]
    point: Vector
    """A point of the plane."""
    normal: Vector
    """The plane's normal."""
    thickness: float = Field(gt=0)
    """Width of the slab around the plane (scan units)."""
    max_angle: float = Field(30.0, gt=0, le=90)
    """Largest angle between a face's normal and the plane's normal (degrees; either orientation)."""


class BoxRule(_Section):
    """Faces whose centre lies inside an axis-aligned box."""

    kind: Literal["box"]
    min: Vector
    """The box's minimum corner."""
    max: Vector
    """The box's maximum corner."""


class CylinderRule(_Section):
    """Faces whose centre lies inside a cylinder (optionally capped along its axis)."""

    kind: Literal["cylinder"]
    point: Vector
    """A point on the axis."""
    axis: Vector
    """The axis direction."""
    radius: float = Field(gt=0)
    """Radius (scan units)."""
    min: float = float("-inf")
    """Lowest position along the axis from ``point`` (scan units)."""
    max: float = float("inf")
    """Highest position along the axis from ``point``."""


class SphereRule(_Section):
    """Faces whose centre lies inside a sphere."""

    kind: Literal["sphere"]
    centre: Vector
    """The sphere's centre."""
    radius: float = Field(gt=0)
    """Radius (scan units)."""


Rule = Annotated[HalfSpaceRule | BandRule | PlaneRule | BoxRule | CylinderRule | SphereRule,
                 Field(discriminator="kind")]


class LinkSpec(_Section):
    """An external link shown with a segment."""

    label: str = Field(min_length=1)
    """The text shown."""
    url: str
    """An http(s), mailto or doi address."""

    @field_validator("url")
    @classmethod
    def _scheme(cls, value: str) -> str:
        from .model import LINK_SCHEMES

        if not value.lower().startswith(LINK_SCHEMES):
            raise ValueError("only http(s), mailto and doi links are allowed")
        return value


class SegmentSpec(_Section):
    """A named part of the object, and how its faces are chosen: one input file of its own, a rule,
    or values of the input's label attribute. A segment with none of the three takes the faces no
    other segment takes."""

    id: str = Field(pattern=_SLUG.pattern, max_length=64)
    """Stable ASCII id: lowercase letters, digits, - and _ (no dots); node name, HTML id, file names."""
    name: str = Field(min_length=1)
    """The human name shown in tables and panels."""
    description: str = ""
    """A sentence or paragraph about the part."""
    material: str = ""
    """Material (e.g. "Carrara marble")."""
    period: str = ""
    """Construction period or date (e.g. "12th century", "1560-1572")."""
    notes: str = ""
    """Further notes (condition, restorations, ...)."""
    colour: tuple[int, int, int] | str | None = None
    """Display colour: [r, g, b] (0-255) or "#rrggbb"; default: a palette colour."""
    links: tuple[LinkSpec, ...] = ()
    """External links (archive records, bibliography)."""
    metadata: dict[str, str] = {}
    """Further key/value facts shown with the segment."""
    input: Path | None = None
    """This segment's own input file (e.g. exported by CloudCompare's Segment tool)."""
    rule: Rule | None = None
    """A geometric rule choosing the faces."""
    labels: tuple[int, ...] = ()
    """Values of the label attribute (``segmentation.attribute``) that belong to this segment."""

    @field_validator("colour")
    @classmethod
    def _colour(cls, value):
        if isinstance(value, str):
            if not re.fullmatch(r"#[0-9a-fA-F]{6}", value):
                raise ValueError('must be "#rrggbb" or [r, g, b]')
            return tuple(int(value[i:i + 2], 16) for i in (1, 3, 5))
        if value is not None and not all(0 <= c <= 255 for c in value):
            raise ValueError("components must be 0-255")
        return value

    @model_validator(mode="after")
    def _one_source(self) -> "SegmentSpec":
        given = [name for name, v in (("input", self.input), ("rule", self.rule), ("labels", self.labels)) if v]
        if len(given) > 1:
            raise ValueError(f"give at most one of input, rule and labels (got {' and '.join(given)})")
        return self

    @property
    def selector(self) -> str:
        if self.input is not None:
            return "input"
        if self.rule is not None:
            return "rule"
        return "labels" if self.labels else "rest"


class AutoSegmentation(_Section):
    """``publisher segment --auto``: proposals for a person to name and edit."""

    method: Literal["planes", "regions", "components"] = "planes"
    """"planes": principal planes by RANSAC; "regions": region growing on face normals (parts meet at
    creases); "components": connected pieces."""
    max_planes: int = Field(12, ge=1, le=64)
    """planes: how many planes to look for at most."""
    distance: float = Field(0.01, gt=0, le=0.5)
    """planes: inlier distance as a fraction of the bounding-box diagonal."""
    max_angle: float = Field(20.0, gt=0, le=90)
    """planes: largest angle (degrees) between an inlier face's normal and the plane's; regions: the
    largest turn of the normal across an edge inside a region is ``max_angle`` / 2."""
    min_share: float = Field(0.01, ge=0, le=0.5)
    """Parts with less of the surface area join the "rest" part."""
    iterations: int = Field(400, ge=10, le=100_000)
    """planes: RANSAC hypotheses per plane."""
    seed: int = 0
    """Random seed (the same seed gives the same proposal)."""


class Segmentation(_Section):
    """How segments are made and kept through the levels of detail."""

    auto: AutoSegmentation = AutoSegmentation()
    """Settings of automatic proposals."""

    attribute: str = "label"
    """The input's label attribute for segments chosen by ``labels``: per-face labels, or the name of
    a per-vertex scalar field (e.g. CloudCompare's "scalar_Classification")."""
    cut: bool = True
    """Cut faces exactly on the planes of halfspace and band rules."""
    borders: Literal["exact", "follow"] = "exact"
    """"exact": every level keeps the full mesh's segment borders vertex for vertex (no crack can
    open; borders cost faces at low levels); "follow": the whole mesh is decimated at once and borders
    follow the faces (no cracks either; borders get ragged)."""


class Outputs(_Section):
    """What the build writes."""

    lod_meshes: tuple[Literal["ply", "glb"], ...] = ("ply", "glb")
    """Mesh files written for every level under ``lods/``: "ply" (binary PLY naming its texture file:
    the input's own JPEG or PNG, once, when the levels share it unchanged; ``<level>.png`` when baked)
    and "glb" (glTF 2.0 binary, texture embedded, one node per segment)."""
    redistribution: Literal["auto", "allowed", "forbidden"] = "auto"
    """Whether the level meshes (``lods/``) may be handed on: "auto" decides from ``object.licence``
    (left out for rightsstatements.org In Copyright statements, "LicenseRef-" licences and
    "NOASSERTION"; kept for open licences); the PDF and HTML deliverables are written either way."""
    report: bool = True
    """Write ``report/`` (deviation.json, .csv, .md; sizes.json, .csv, .md)."""
    bag: bool = False
    """Package the output folder as a BagIt bag (payload under ``data/``, rights, licence and
    identifier in ``bag-info.txt``); ``publisher build --bag`` turns it on."""


class Budget(_Section):
    """A size budget for the e-mail deliverable ``<id>-email.zip`` (the single-file page, zipped)."""

    email: int | None = None
    """Largest size of the e-mail zip, in bytes or as text ("10MB", "9.5 MB", "25MiB"; kB/MB/GB are
    powers of 1000, KiB/MiB/GiB of 1024); the build carries the largest level, then the largest
    texture size, whose zip fits, and says what it chose and why. Unset: no budget (``publisher
    build --budget`` sets it)."""

    @field_validator("email", mode="before")
    @classmethod
    def _size(cls, value):
        if isinstance(value, str):
            return parse_size(value)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and not value >= 1:
            raise ValueError("must be a positive size")
        return value


_SIZE = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*([kmgt]?i?b?)\s*$", re.IGNORECASE)
_UNITS = {"": 1, "B": 1, "K": 1000, "KB": 1000, "M": 1000**2, "MB": 1000**2, "G": 1000**3, "GB": 1000**3,
          "T": 1000**4, "TB": 1000**4, "KIB": 1024, "MIB": 1024**2, "GIB": 1024**3, "TIB": 1024**4}


def parse_size(text: str) -> int:
    """Bytes of a size such as "10MB", "9.5 MB", "25MiB", "800kB" or "1000000"."""
    match = _SIZE.match(str(text))
    factor = _UNITS.get(match.group(2).upper()) if match else None
    if factor is None:
        raise ValueError(f"not a size: {text!r} (write e.g. 10MB, 9.5 MB, 25MiB or a number of bytes)")
    size = int(float(match.group(1)) * factor)
    if size < 1:
        raise ValueError("must be a positive size")
    return size


class Project(_Section):
    """A whole project file."""

    object: ObjectMetadata
    """The heritage object and its rights."""
    inputs: tuple[InputFile, ...] = ()
    """The scan files (none when every segment has its own input file)."""
    units: Literal["m", "cm", "mm", "in", "ft", "unknown"] = "unknown"
    """Units of the scan's coordinates."""
    up_axis: Literal["x", "y", "z", "-x", "-y", "-z"] = "z"
    """The axis that points up in the scan."""
    reconstruct: Reconstruction = Reconstruction()
    """Point cloud reconstruction settings."""
    segments: tuple[SegmentSpec, ...] = ()
    """The object's named parts, in order of precedence (the first segment whose rule takes a face
    gets it). None: the whole model is one segment."""
    segmentation: Segmentation = Segmentation()
    """Segmentation settings."""
    lods: Lods = Lods()
    """Levels of detail."""
    texture: TextureSettings = TextureSettings()
    """Texture atlas and baking."""
    html: HtmlSettings = HtmlSettings()
    """The offline WebGL bundle."""
    pdf: PdfSettings = PdfSettings()
    """The 3D PDF report."""
    outputs: Outputs = Outputs()
    """Outputs."""
    budget: Budget = Budget()
    """Size budget of the e-mail deliverable."""
    base_dir: Path = Path(".")
    """Folder the input paths are relative to (set from the project file's location, not written)."""

    def input_paths(self) -> list[Path]:
        """The files to read: the inputs, or each segment's own file, in order."""
        if self.segments and self.segments[0].input is not None:
            return [self.base_dir / seg.input for seg in self.segments]
        return [(self.base_dir / item.path) for item in self.inputs]

    @model_validator(mode="after")
    def _inputs(self) -> "Project":
        per_segment = bool(self.segments) and self.segments[0].input is not None
        if per_segment and self.inputs:
            raise ValueError("inputs: give either [[inputs]] or one input per segment, not both")
        if not per_segment and not self.inputs:
            raise ValueError("inputs: no input; add an [[inputs]] entry with a path")
        if self.budget.email is not None and not self.html.enabled:
            raise ValueError("budget.email: the budget is for the HTML e-mail zip, but html.enabled is false")
        return self

    @field_validator("segments")
    @classmethod
    def _segments(cls, segments: tuple[SegmentSpec, ...]) -> tuple[SegmentSpec, ...]:
        ids = [seg.id for seg in segments]
        dupes = _repeated(ids)
        if dupes:
            raise ValueError(f"ids must be unique; repeated: {', '.join(dupes)}")
        rests = [seg.id for seg in segments if seg.selector == "rest"]
        if len(rests) > 1:
            raise ValueError(f"only one segment may take the remaining faces; {', '.join(rests)} "
                             "have no input, rule or labels")
        by_file = [seg.selector == "input" for seg in segments]
        if any(by_file) and not all(by_file):
            raise ValueError("when one segment has its own input file, every segment needs one")
        seen: dict[int, str] = {}
        for seg in segments:
            for label in seg.labels:
                if label in seen:
                    raise ValueError(f"label {label} is given to both {seen[label]} and {seg.id}")
                seen[label] = seg.id
        return segments


def _dotted(loc: tuple) -> str:
    return ".".join(str(part) for part in loc) or "(top level)"


def _message(error: dict) -> str:
    text = error["msg"]
    if text.startswith("Value error, "):
        text = text[len("Value error, ") :]
    if error["type"] == "extra_forbidden":
        text = "unknown option"
    elif error["type"] == "missing":
        text = "required option is missing"
    return text


def project_from_dict(data: dict, *, source: Path, base_dir: Path | None = None) -> Project:
    """Validate an already-parsed project; errors name ``source`` and the dotted field."""
    if "base_dir" in data:
        raise ConfigError("unknown option", path=source, where="base_dir")
    try:
        return Project.model_validate({**data, "base_dir": base_dir or source.parent})
    except ValidationError as exc:
        first = exc.errors()[0]
        where = _dotted(first["loc"])
        text = _message(first)
        # checks across several options name their field as a "field: " prefix of the message
        match = re.match(r"^([a-z_][a-z0-9_.]*): (.*)$", text, re.S)
        if match and first["type"] == "value_error":
            field, text = match.groups()
            where = f"{where}.{field}" if first["loc"] else field
        extra = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        got = first.get("input")
        shown = "" if first["type"] in ("missing", "extra_forbidden") or isinstance(got, (dict, list, tuple)) else f", got {got!r:.60}"
        raise ConfigError(f"{text}{shown}{extra}", path=source, where=where) from None


def load_project(path: str | Path) -> Project:
    """Read and validate a project file."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError("is a folder, expected a project file (publisher.toml)", path=path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ConfigError("no such file", path=path) from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"not UTF-8 text (byte {exc.start})", path=path) from None
    except OSError as exc:
        raise ConfigError(f"cannot read: {exc.strerror}", path=path) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"not valid TOML: {exc}", path=path) from None
    return project_from_dict(data, source=path, base_dir=path.resolve().parent)
