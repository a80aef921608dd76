"""The project file ``publisher.toml``: a pydantic schema with one docstring per option.

``load_project(path)`` reads and validates it; every problem becomes a :class:`ConfigError` naming the
file and the dotted field (``reconstruct.depth``, ``lods.levels.2.ratio``), and every check that needs
only the file (across sections too) runs here, before any stage. Paths in the file are relative to the
file's folder. Unknown keys are errors, so a typo never silently falls back to a default.

Each option's docstring says what it does, its default and its trade-off (``publisher init`` copies
them into the starter file as comments); the measurements behind the defaults are in
``benchmarks/RESULTS.md``. Sections that steer the build are ``*Settings`` models, the ones that
describe the object ``*Metadata``.
"""

from __future__ import annotations

import os
import re
import tomllib
import warnings
from datetime import date
from pathlib import Path
from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    ByteSize,
    ConfigDict,
    Field,
    TypeAdapter,
    ValidationError,
    ValidatorFunctionWrapHandler,
    field_validator,
    model_validator,
)

from .errors import ConfigError, PublisherWarning
from .licences import normalise_licence, requires_attribution
from .paper import PAGE_SIZES_MM, drawing_area

__all__ = [
    "AcquisitionMetadata",
    "ObjectMetadata",
    "InputFile",
    "ReconstructionSettings",
    "LodLevel",
    "LodSettings",
    "TextureSettings",
    "HtmlSettings",
    "PdfSettings",
    "ChapterSpec",
    "ReportSettings",
    "TourStepSpec",
    "TourSpec",
    "StyleSettings",
    "REPORT_PARTS",
    "OutputSettings",
    "BudgetSettings",
    "LimitsSettings",
    "SegmentSpec",
    "AnnotationSpec",
    "AnnotationImageSpec",
    "NamedViewSpec",
    "CATEGORIES",
    "SectionSpec",
    "ElevationSpec",
    "ELEVATION_SIDES",
    "DrawingSettings",
    "DRAWING_SCALES",
    "ANNOTATION_GROUP",
    "AutoSegmentationSettings",
    "SegmentationSettings",
    "LinkSpec",
    "Rule",
    "Project",
    "load_project",
    "read_utf8",
    "project_from_dict",
    "DEFAULT_RATIOS",
]

DEFAULT_RATIOS = (0.75, 0.50, 0.25, 0.10, 0.01)
"""The paper's decimation levels (Table 1): 75, 50, 25, 10 and 1 % of the full mesh's faces."""

_SLUG = re.compile(r"^[a-z0-9][a-z0-9_-]*$")
LANGUAGE_TAG = r"^[a-z]{2,3}(-[A-Za-z0-9]{1,8})*$"
"""A BCP 47 language tag as offices write them: "en", "fr", "de-CH", "sr-Latn"."""


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)


class AcquisitionMetadata(_Section):
    """How the scan was made (shown in the report's provenance section)."""

    method: str = ""
    """Acquisition method, e.g. "photogrammetry", "terrestrial laser scanning"; default empty."""
    instrument: str = ""
    """Camera or scanner make and model; default empty."""
    software: str = ""
    """Software that produced the input (e.g. "Agisoft Metashape 2.1"); default empty."""
    date: str = ""
    """Date of the survey, ISO 8601 (YYYY, YYYY-MM or YYYY-MM-DD); default empty."""
    operator: str = ""
    """Who carried out the survey; default empty."""
    notes: str = ""
    """Free text: ground sampling distance, number of images, registration error, ...; default empty."""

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


def _check_markup(value: str) -> str:
    """``value`` when it is text of the annotation Markdown subset with allowed links only."""
    from .markup import MarkupError, parse_markup

    try:
        parse_markup(value)
    except MarkupError as exc:
        raise ValueError(str(exc)) from None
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
    """Title of the object, e.g. "Doric column, east portico" (required)."""
    identifier: str = Field(min_length=1, pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
    """Stable inventory identifier; also the base name of output files (letters, digits, . _ -; required)."""
    institution: str = ""
    """Institution that holds the object or publishes the model; default empty."""
    creators: tuple[str, ...] = ()
    """People or bodies who made the model; default none."""
    date: str = ""
    """Date of the model (ISO 8601: YYYY, YYYY-MM or YYYY-MM-DD); default empty."""
    description: str = ""
    """A paragraph describing the object; default empty."""
    licence: str = Field(min_length=1)
    """An SPDX licence id or expression ("CC-BY-4.0", "CC0-1.0", "LicenseRef-..."), a rightsstatements.org
    URI (https://rightsstatements.org/vocab/InC/1.0/) or the Public Domain Mark URI (required). In
    Copyright, LicenseRef- and NOASSERTION keep the level meshes out of the deliverable."""
    attribution: str = ""
    """The credit line shown wherever the model is shown; default empty, which a BY licence warns about."""
    acquisition: AcquisitionMetadata = AcquisitionMetadata()
    """How the scan was made."""
    language: str = Field("en", pattern=LANGUAGE_TAG)
    """Language of the deliverables as a BCP 47 tag; default "en". The generated headings exist in en, fr,
    it, de and es (others fall back to English); hyphenation follows it on the latex engine."""

    @field_validator("licence")
    @classmethod
    def _licence(cls, value: str) -> str:
        return normalise_licence(value)

    @field_validator("date")
    @classmethod
    def _iso_date(cls, value: str) -> str:
        return _check_iso_date(value)


class InputFile(_Section):
    """One input scan file (PLY, OBJ, glTF/GLB, LAS/LAZ, E57, XYZ/PTS)."""

    path: Path
    """Path to the file, relative to the project file (required)."""


class ReconstructionSettings(_Section):
    """Point cloud to surface: normals, screened Poisson, trimming of invented surface, colour transfer.

    Skipped when the input is already a mesh (unless ``points_from_mesh`` is set)."""

    points_from_mesh: bool = False
    """Treat a mesh input's vertices as a point cloud and reconstruct anyway; default off (the mesh is
    used as it is)."""
    normals: Literal["auto", "compute", "keep"] = "auto"
    """"keep" the input's normals, "compute" them always, or "auto" (default): keep them when present.
    Computed normals are consistent but smooth over the scanner's own."""
    normal_neighbours: int = Field(10, ge=3, le=200)
    """Points in the neighbourhood that estimates a normal; default 10. More is smoother and slower."""
    normal_smoothing: int = Field(0, ge=0, le=20)
    """Smoothing iterations of the estimated normals; default 0. Smoothing calms noise, rounds edges."""
    depth: int | Literal["auto"] = "auto"
    """Octree depth of screened Poisson (the paper compares 8 to 14); default "auto": follows the point
    density, about two faces per input point, 8 to 14. Deeper: more faces and time, no more detail."""
    full_depth: int = Field(5, ge=2, le=12)
    """Depth up to which the octree is complete; default 5. Higher fills empty space at a cost in time."""
    samples_per_node: float = Field(1.5, gt=0, le=50)
    """Minimum points per octree node; default 1.5. Raise it for noisy clouds: smoother, less detail."""
    point_weight: float = Field(4.0, ge=0, le=100)
    """Screening weight: how strongly the surface is pulled to the points; default 4 (0 = plain
    Poisson). Higher follows the points more closely, noise included."""
    refine_neighbours: int = Field(40, ge=0, le=200)
    """After Poisson, each vertex is moved onto a quadric fitted to this many nearest points; default 40.
    It averages out more of a noisy cloud's noise; 0 keeps Poisson's surface (faster)."""
    trim: bool = True
    """Remove the surface Poisson invents where there were no points; default on. Off keeps a closed
    surface, with invented parts."""
    trim_spacing_factor: float = Field(4.0, gt=0, le=100)
    """Faces with a vertex farther than this many local point spacings from every input point are
    removed; default 4. Lower trims closer to the points and may open holes in sparse parts."""
    trim_max_fraction: float = Field(0.01, gt=0, le=0.5)
    """Upper bound of the trim distance as a fraction of the bounding-box diagonal; default 0.01. Higher
    keeps more surface over gaps in sparse clouds."""
    min_component_fraction: float = Field(0.005, ge=0, le=0.5)
    """After trimming, connected pieces with fewer than this share of the faces are removed; default
    0.005. Higher cleans more debris and may drop small real parts."""
    min_points: int = Field(100, ge=4)
    """A cloud with fewer points is refused as input; default 100."""
    threads: int = Field(default_factory=lambda: os.cpu_count() or 1, ge=1, le=256)
    """Threads for Poisson (default: every core). The surface is the same for any count; fewer threads
    leave cores to other work."""
    tiles: float | Literal["off", "auto"] = "auto"
    """Cut the cloud into cubic tiles of this edge length (scan units), reconstructed one by one and
    stitched; "off" never; "auto" (default) only for clouds too large to reconstruct at once. Smaller
    tiles need less memory per task and spread over more workers; each adds a seam."""
    tile_overlap: float = Field(8.0, ge=2, le=64)
    """Margin around each tile, in Poisson cells, whose points the tile also reconstructs; default 8.
    Wider makes the surfaces at the seams agree more closely, at the cost of points computed twice."""

    @field_validator("depth", mode="wrap")
    @classmethod
    def _depth(cls, value, handler):
        if value != "auto" and (isinstance(value, bool) or not isinstance(value, int) or not 5 <= value <= 16):
            raise ValueError('an octree depth from 5 to 16, or "auto"')
        return value

    @field_validator("tiles", mode="wrap")
    @classmethod
    def _tiles(cls, value, handler):
        if value in ("off", "auto"):
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
            raise ValueError('a tile edge length (a positive number), "auto" or "off"')
        return float(value)

    @model_validator(mode="after")
    def _depths(self) -> ReconstructionSettings:
        if self.depth != "auto" and self.full_depth > self.depth:
            raise ValueError("full_depth: must not exceed depth")
        return self


class LodLevel(_Section):
    """One level of detail: a share of the full mesh's faces, or a face count."""

    name: str | None = Field(None, pattern=_SLUG.pattern)
    """ASCII name used in file names; default from the target: "d75" for ratio 0.75, "df20000" for
    20000 faces ("r..." for remesh)."""
    ratio: float | None = Field(None, gt=0, lt=1)
    """Target share of the full mesh's faces (0.25 = 25 %); default none: give this or ``faces``."""
    faces: int | None = Field(None, ge=4)
    """Target face count; default none: give this or ``ratio``."""
    method: Literal["quadric", "remesh"] = "quadric"
    """"quadric" (default): quadric edge collapse, keeps the scan's vertices; "remesh": resamples the
    surface into even triangles, then re-transfers colour (slower, loses sharp detail)."""

    @model_validator(mode="after")
    def _one_target(self) -> LodLevel:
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


class LodSettings(_Section):
    """Levels of detail made from the full-resolution mesh."""

    levels: tuple[LodLevel, ...] = tuple(LodLevel(ratio=r) for r in DEFAULT_RATIOS)
    """The levels, largest first; default 75, 50, 25, 10 and 1 % by quadric edge collapse."""
    cascade: bool = True
    """Decimate each level from the previous one; default on. Faster; off decimates every level from
    the full mesh (slightly closer to it)."""
    preserve_boundary: bool = True
    """Keep open borders of the surface in place while decimating; default on. A level whose border
    vertices pass a tenth of its faces simplifies them anyway (its paradata says so). Off spends fewer faces
    on borders, which then shrink."""
    boundary_weight: float = Field(1.0, gt=0, le=1000)
    """How strongly borders are kept (MeshLab's boundary weight); default 1."""
    quality_threshold: float = Field(0.3, ge=0, le=1)
    """Penalise collapses that create thin triangles (0..1); default 0.3. Higher: rounder triangles,
    slightly larger deviation."""
    preserve_normals: bool = True
    """Refuse collapses that flip face normals; default on. Off decimates further, with folds."""
    planar_quadric: bool = True
    """Add planar quadrics; default on: better triangles on flat areas, a little slower."""
    recolour: bool = True
    """Re-transfer vertex colour from the full-resolution mesh after decimation; default on (always on
    for remesh). Off is faster; colours then blur with each level."""
    remesh_algorithm: Literal["uniform", "marching_cubes"] = "uniform"
    """Remesh levels: "uniform" (default) volumetric resampling of the surface, or "marching_cubes" on
    an APSS implicit surface (smoother, slower)."""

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

    @property
    def names(self) -> tuple[str, ...]:
        """Every level a build makes: "full", then the configured levels' labels."""
        return ("full", *(level.label for level in self.levels))


class TextureSettings(_Section):
    """UV atlas and colour baked from the full-resolution source (the paper's section 3.4)."""

    enabled: bool = True
    """Bake a texture for each level; default on. Off keeps per-vertex colour: no atlas to compute,
    colour only as fine as the level's vertices."""
    size: Annotated[int, Field(ge=64, le=16384)] = 2048
    """The largest baked texture's edge in pixels (a power of two); default 2048. Each level's own size
    follows its faces and the source's colour below it; a larger cap holds finer colour on big levels
    and costs four times the bytes per doubling."""
    padding: int = Field(4, ge=0, le=64)
    """Texels each chart is grown by, so seams do not bleed; default 4. More is safer at small mipmap
    levels and wastes texture space."""
    max_faces: int = Field(300_000, ge=1)
    """Levels with more faces keep per-vertex colour (their vertices are dense enough); default 300,000."""
    max_chart_area_fraction: float = Field(0.01, gt=0, le=1)
    """Largest chart as a fraction of the surface area; default 0.01. Larger charts mean fewer seams and
    a much slower, less even packing."""
    min_size: Annotated[int, Field(ge=64, le=16384)] = 256
    """Smallest baked texture edge in pixels (default 256); smaller would leave the atlas' charts and
    gutters too little room, larger makes the smallest levels heavier."""
    texels_per_sample: float = Field(8.0, gt=0, le=1024)
    """Texels a level's texture holds per colour value of the source (a vertex, or a texel of its own
    texture; default 8): more shows the source's colour more faithfully, in more bytes."""
    min_texels_per_face: float = Field(8.0, gt=0)
    """Texels per face a baked texture has at least (default 8), so every triangle gets some colour;
    more makes the larger levels' textures larger."""
    max_texels_per_face: float = Field(256.0, gt=0)
    """Texels per face a baked texture has at most (default 256), so a level of few faces is not
    outweighed by its image; more gives small levels sharper colour and more bytes."""
    vertex_colour_share: float = Field(0.2, ge=0, le=1)
    """A level whose vertices number at least this share of the source's colour values keeps
    per-vertex colour instead of a texture (default 0.2); 1 bakes nearly every level, 0 none."""

    _power_of_two = field_validator("size", "min_size")(lambda cls, value: _check_power_of_two(value))


class HtmlSettings(_Section):
    """The offline WebGL deliverable: OUT/html/ (folder), OUT/<id>.html (single file), OUT/<id>-email.zip."""

    enabled: bool = True
    """Write the HTML deliverables; default on."""
    lods: tuple[str, ...] | Literal["auto"] = "auto"
    """Level names the viewer carries (e.g. ["d25", "d1"]), or "auto" (default): the levels up to
    ``max_faces``, at most ``max_levels``."""
    max_faces: int = Field(500_000, ge=100)
    """With lods = "auto": the largest level (faces) the page carries; default 500,000. More detail
    makes a larger page that opens more slowly."""
    max_levels: int = Field(3, ge=1, le=8)
    """With lods = "auto": how many levels the page carries, spread evenly in log(faces) (e.g. full, d10
    and d1); default 3. More levels switch more smoothly and add bytes."""
    texture_size: int = Field(2048, ge=64, le=8192)
    """Largest texture edge in the page, in pixels (downscaled to fit); default 2048."""
    texture_quality: int = Field(85, ge=10, le=100)
    """JPEG quality of the page's textures; default 85. Higher is sharper and larger."""
    position_bits: int = Field(14, ge=8, le=16)
    """Quantisation of positions along the model's longest edge, in bits; default 14 (as gltfpack:
    1/16384 of the edge). 16 bits are four times finer and make larger files."""
    uv_bits: int = Field(12, ge=8, le=16)
    """Quantisation of texture coordinates, in bits; default 12 (one step per texel of a 4096 px
    texture). More bits only help larger textures."""
    codec: Literal["meshopt", "draco", "auto"] = "meshopt"
    """Geometry compression: "meshopt" (default; decodes fastest, its decoder is in the viewer),
    "draco" (smaller pages on large scans, much slower to decode, adds Draco's decoder to the page) or
    "auto" (whichever single file is smaller): choose draco or auto when size matters more than speed."""
    normals: Literal["computed", "stored"] = "computed"
    """Vertex normals of the page's levels: "computed" (default) after decoding from the faces, welded
    across segment borders and seams (smaller pages, slower to open); "stored": the scan's own (8-bit
    octahedral), when opening speed matters more than size."""
    watermark: str = ""
    """Text drawn over the model (e.g. "Preview - not for publication"); default none."""
    compress_payload: bool = True
    """Gzip the model data and the single file's viewer script, written almost raw in a windows-1252
    page; default on. Off: plain base64 and an inline viewer (larger; for debugging)."""

    _power_of_two = field_validator("texture_size")(lambda cls, value: _check_power_of_two(value))


class PdfSettings(_Section):
    """The 3D PDF report: OUT/<id>.pdf, with the model's segments as parts of the model tree."""

    enabled: bool = True
    """Write the PDF report; default on."""
    engine: Literal["auto", "latex", "native"] = "auto"
    """"latex": media9 compiled by TeX (never with shell escape); "native": pages by reportlab, 3D by
    pikepdf (no TeX needed); "auto" (default): latex when TeX with media9 is installed, else native."""
    tex_engine: Literal["auto", "lualatex", "pdflatex"] = "auto"
    """The latex engine's TeX program; "auto" (default) prefers lualatex (Unicode fonts), else pdflatex
    (faster; Latin scripts only, other characters become a visible placeholder)."""
    tex_timeout: float = Field(120.0, gt=0, le=3600)
    """Seconds one TeX run may take before the build fails; default 120."""
    lod: str = "auto"
    """The level embedded: a level name ("d25", "full"), or "auto" (default): the largest level whose
    compressed U3D stays under ``max_u3d_bytes``."""
    max_u3d_bytes: int = Field(10_000_000, ge=1_000)
    """With lod = "auto": the cap of the compressed U3D stream, in bytes; default 10,000,000 (keeps the
    report under common e-mail attachment limits). Higher embeds more detail."""
    normals: bool = False
    """Store per-vertex normals in the U3D; default off: viewers recompute them from the faces, and
    stored normals make the stream much larger."""
    position_step: float | Literal["auto", "off"] = "auto"
    """Grid positions are snapped to (scan units, rounded down to a power of two; progressive meshes are
    coded on it); "auto" (default): 1/2^14 of the diagonal, finer than MeshLab's export; "off": float32
    positions (base meshes only, larger)."""
    colour_bits: int = Field(6, ge=1, le=8)
    """Bits kept per channel of vertex colours; default 6 (64 levels, invisible on scan colour). 8 is
    exact and makes longer colour indices."""
    mesh_encoding: Literal["progressive", "base"] = "progressive"
    """"progressive" (default; what Acrobat's and MeshLab's exporters write): one vertex split per
    vertex, several times smaller, for every mesh without stored normals; "base": plain
    float32 base meshes cut into sub-models (``split_models``). Progressive needs a position_step."""
    u3d_layout: Literal["sdk", "single"] = "sdk"
    """How the U3D's blocks are laid out: "sdk" (default) as the reference SDK's own writer does (no
    base mesh, at most 4,096 vertex splits per block, priority updates), the files Acrobat meets;
    "single": a small base mesh and one block per mesh, a few percent smaller, a structure no SDK writes."""
    split_models: bool = True
    """Cut each base-mesh segment into sub-models of under 16,383 vertices under a group node, so face
    indices are arithmetic-coded; default on. Off writes large index arrays as plain 32-bit values."""
    piece_vertices: int = Field(4096, ge=64, le=0x3FFE)
    """With split_models: the most vertices one sub-model holds; default 4096 (12 bits per face index).
    Smaller pieces mean shorter indices and more vertices repeated on their cuts."""
    texture: bool = True
    """Embed the level's texture when it has one; default on. Off (or no texture) uses vertex colours."""
    texture_size: int = Field(2048, ge=64, le=8192)
    """Largest texture edge embedded in the U3D, in pixels (downscaled to fit; a power of two); default
    2048."""
    texture_quality: int = Field(85, ge=10, le=100)
    """JPEG quality of the embedded texture; default 85. Higher is sharper and larger."""
    poster_size: tuple[int, int] = (1600, 1200)
    """Width and height in pixels of the poster, the picture non-Adobe viewers and printouts show in
    place of the 3D model; default [1600, 1200]. Larger is sharper and makes the PDF larger."""
    background: tuple[int, int, int] = (255, 255, 255)
    """Background colour (0-255 RGB) of the 3D view and the poster; default white."""
    lighting: Literal["CAD", "HeadLamp", "White", "Day", "Night", "Hard", "Primary", "Blue", "Red",
                      "Cube", "Artwork"] = "CAD"
    """Lighting scheme of the 3D view; default "CAD"."""
    ghost_opacity: float = Field(0.15, ge=0, le=1)
    """Opacity of the other segments in a segment's "ghost the others" view; default 0.15."""
    html_location: str = ""
    """Where readers find the HTML bundle (a URL or a path on the delivery medium), named on the "how to
    view in 3D" page; default empty: "html/index.html and <id>.html beside this PDF"."""
    allow_printing: bool = True
    """With an owner password: whether readers may print; default yes."""
    allow_copying: bool = False
    """With an owner password: whether readers may copy text and images; default no."""
    allow_changes: bool = False
    """With an owner password: whether readers may modify, annotate or fill in the document; default no."""
    owner_password: str = ""
    """Encrypt the PDF (AES-256) with these permissions; default empty: no encryption, no restrictions."""
    profile: Literal["default", "pdf/a-4e"] = "default"
    """"default" (default): not PDF/A, no attachments. "pdf/a-4e": an archival PDF/A-4e file (ISO 19005-4:
    3D kept, the level and a manifest attached, larger), without JavaScript or encryption, so the latex
    engine's view buttons become plain 3D view links."""
    associated_level: Literal["glb", "ply", "none"] = "glb"
    """With profile "pdf/a-4e": the embedded level attached as an associated source file, "glb" (default,
    self-contained), "ply" (with its texture) or "none" (a smaller file). Never when lods/ is withheld."""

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

    @model_validator(mode="after")
    def _archival_unencrypted(self) -> PdfSettings:
        if self.profile == "pdf/a-4e" and self.owner_password:
            raise ValueError('owner_password: must be empty with pdf.profile = "pdf/a-4e" (PDF/A forbids encryption)')
        return self


Vector = tuple[float, float, float]


class HalfSpaceRule(_Section):
    """Faces on the side of a plane that ``normal`` points to; crossing faces are cut on the plane."""

    kind: Literal["halfspace"]
    """Selects this rule: "halfspace"."""
    point: Vector
    """A point of the plane (scan coordinates)."""
    normal: Vector
    """The plane's normal, pointing into the selected side."""


class BandRule(_Section):
    """Faces between two heights along an axis; crossing faces are cut on both planes."""

    kind: Literal["band"]
    """Selects this rule: "band"."""
    axis: Literal["x", "y", "z"] = "z"
    """The axis the heights are measured along; default "z" (usually the up axis)."""
    min: float = float("-inf")
    """Lower height (scan units); default none (no lower bound)."""
    max: float = float("inf")
    """Upper height (scan units); default none (no upper bound)."""

    @model_validator(mode="after")
    def _ordered(self) -> BandRule:
        if not self.min < self.max:
            raise ValueError("min must be below max")
        return self


class PlaneRule(_Section):
    """Faces whose centre lies within ``thickness / 2`` of a plane and whose normal is within
    ``max_angle`` of the plane's (a wall, a floor)."""

    kind: Literal["plane"]
    """Selects this rule: "plane"."""
    point: Vector
    """A point of the plane."""
    normal: Vector
    """The plane's normal."""
    thickness: float = Field(gt=0)
    """Width of the slab around the plane (scan units)."""
    max_angle: float = Field(30.0, gt=0, le=90)
    """Largest angle between a face's normal and the plane's normal (degrees; either orientation);
    default 30. Larger takes rougher parts of the surface."""


class BoxRule(_Section):
    """Faces whose centre lies inside an axis-aligned box."""

    kind: Literal["box"]
    """Selects this rule: "box"."""
    min: Vector
    """The box's minimum corner."""
    max: Vector
    """The box's maximum corner."""


class CylinderRule(_Section):
    """Faces whose centre lies inside a cylinder (optionally capped along its axis)."""

    kind: Literal["cylinder"]
    """Selects this rule: "cylinder"."""
    point: Vector
    """A point on the axis."""
    axis: Vector
    """The axis direction."""
    radius: float = Field(gt=0)
    """Radius (scan units)."""
    min: float = float("-inf")
    """Lowest position along the axis from ``point`` (scan units); default none (uncapped)."""
    max: float = float("inf")
    """Highest position along the axis from ``point``; default none (uncapped)."""


class SphereRule(_Section):
    """Faces whose centre lies inside a sphere."""

    kind: Literal["sphere"]
    """Selects this rule: "sphere"."""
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


class EvidenceSpec(_Section):
    """What a segment's geometry rests on (the London Charter's evidence and hypothesis), for the
    paradata: a table ``evidence = { kind = "restored", basis = "...", sources = [...] }``."""

    kind: Literal["surveyed", "restored", "reconstructed", "hypothesis"] = "surveyed"
    """"surveyed" (default): measured as it stands; "restored": measured, but a part restored in the past;
    "reconstructed": modelled from evidence where the object is lost; "hypothesis": modelled from conjecture."""
    basis: str = ""
    """The evidence or reasoning the kind rests on, in words; default empty."""
    sources: tuple[LinkSpec, ...] = ()
    """The documents it rests on (archive records, drawings, publications); default none."""
    decided_by: str = ""
    """Who judged it; default empty: ``paradata.author``."""
    date: str = ""
    """When it was judged (ISO 8601: YYYY, YYYY-MM or YYYY-MM-DD); default empty."""

    @field_validator("date")
    @classmethod
    def _iso_date(cls, value: str) -> str:
        return _check_iso_date(value)


class SegmentSpec(_Section):
    """A named part of the object, and how its faces are chosen: one input file of its own, a rule,
    or values of the input's label attribute. A segment with none of the three takes the faces no
    other segment takes."""

    id: str = Field(pattern=_SLUG.pattern, max_length=64)
    """Stable ASCII id: lowercase letters, digits, - and _ (no dots); node name, HTML id, file names."""
    name: str = Field(min_length=1)
    """The human name shown in tables and panels."""
    description: str = ""
    """A sentence or paragraph about the part; default empty."""
    material: str = ""
    """Material (e.g. "Carrara marble"); default empty."""
    period: str = ""
    """Construction period or date (e.g. "12th century", "1560-1572"); default empty."""
    notes: str = ""
    """Further notes (condition, restorations, ...); default empty."""
    colour: tuple[int, int, int] | str | None = None
    """Display colour: [r, g, b] (0-255) or "#rrggbb"; default: a palette colour."""
    links: tuple[LinkSpec, ...] = ()
    """External links (archive records, bibliography); default none."""
    metadata: dict[str, str] = {}
    """Further key/value facts shown with the segment; default none."""
    evidence: EvidenceSpec | None = None
    """What the part's geometry rests on (kind, basis, sources, decided_by, date); default none:
    ``paradata.default_evidence``."""
    input: Path | None = None
    """This segment's own input file (e.g. exported by CloudCompare's Segment tool); default none."""
    rule: Rule | None = None
    """A geometric rule choosing the faces (a table with ``kind`` = "halfspace", "band", "plane", "box",
    "cylinder" or "sphere"); default none."""
    labels: tuple[int, ...] = ()
    """Values of the label attribute (``segmentation.attribute``) that belong to this segment; default
    none."""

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
    def _one_source(self) -> SegmentSpec:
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


CATEGORIES = ("damage", "inscription", "tool mark", "restoration", "sample", "note")
"""The suggested vocabulary of annotation categories (any other text is accepted as well)."""

RESERVED_VIEW_IDS = ("all", "default", "front", "back", "left", "right", "top")
"""View ids the build gives its own views (and prefixes of per-segment and per-annotation views)."""
RESERVED_VIEW_PREFIXES = ("only-", "ghost-", "note-", "section-", "tour-")
ANNOTATION_GROUP = "annotations"
"""The 3D model's group node holding the annotation markers (``note-<id>``, one per annotation)."""


class AnnotationImageSpec(_Section):
    """A photo shown with an annotation: a JPEG or PNG file beside the project file."""

    path: Path
    """The photo file, relative to the project file (required). It is scaled down and stripped of its
    metadata (camera, GPS) in the deliverables."""
    alt: str = Field(min_length=1)
    """What the photo shows, for readers who cannot see it (required)."""
    credit: str = ""
    """Who took the photo, and its licence when it differs from the model's; default empty."""


class AnnotationSpec(_Section):
    """An observation tied to a place on the object: a crack, an inscription, a sampling point. Give a
    ``position`` or a ``segment``; the deliverables show it as a numbered pin, in a list and a table."""

    id: str = Field(pattern=_SLUG.pattern, max_length=64)
    """Stable ASCII id: lowercase letters, digits, - and _ (required); names its 3D view and marker."""
    title: str = Field(min_length=1)
    """The short title shown beside the number (required)."""
    text: str = ""
    """What was found: plain text or short Markdown (*emphasis*, **strong**, [links](https://...), lists;
    raw HTML shows as text); default empty."""
    position: Vector | None = None
    """The point (x, y, z in scan units, the file's own coordinates, absolute when georeferenced); a point
    off the surface is moved to the nearest surface point, with a warning. Default none: give this or
    ``segment``."""
    segment: str | None = None
    """A segment id: the annotation is placed at a representative point of that segment, facing the
    default view. Default none: give this or ``position``."""
    normal: Vector | None = None
    """The direction the pin points to (and its view looks from); default: the surface's normal there."""
    category: str = ""
    """Free text; suggested: damage, inscription, tool mark, restoration, sample, note. Pins share a
    colour per category; default empty."""
    date: str = ""
    """Date of the observation (ISO 8601: YYYY, YYYY-MM or YYYY-MM-DD); default empty."""
    author: str = ""
    """Who made the observation; default empty."""
    links: tuple[LinkSpec, ...] = ()
    """External links (reports, archive records); default none."""
    image: AnnotationImageSpec | None = None
    """A photo with its alt text and credit; default none."""
    view: str | None = None
    """The id of a [[views]] camera that shows this annotation best; default: a view fitted around it."""

    @field_validator("date")
    @classmethod
    def _iso_date(cls, value: str) -> str:
        return _check_iso_date(value)

    _markup = field_validator("text")(lambda cls, value: _check_markup(value))

    @model_validator(mode="after")
    def _one_place(self) -> AnnotationSpec:
        if (self.position is None) == (self.segment is None):
            raise ValueError("give exactly one of position or segment")
        if self.normal is not None and not sum(c * c for c in self.normal) > 0:
            raise ValueError("normal: must not be the zero vector")
        return self


class NamedViewSpec(_Section):
    """A named camera: where it stands and looks, how it projects, and which segments it shows. Give
    ``eye`` (and optionally ``target``, ``up``), or ``azimuth``/``elevation`` (and optionally
    ``distance``) around the target; the views appear in this order in the PDF and the page."""

    id: str = Field(pattern=_SLUG.pattern, max_length=64)
    """Stable ASCII id (required); annotations and the report refer to the view by it."""
    title: str = Field(min_length=1)
    """The name shown in the view menus (required)."""
    eye: Vector | None = None
    """The camera position (scan units, the file's coordinates); default none: placed by azimuth and
    elevation."""
    target: Vector | None = None
    """The point looked at and orbited (scan units); default: the centre of the model."""
    up: Vector | None = None
    """The direction that is up on screen; default: the project's up axis."""
    azimuth: float = Field(0.0, ge=-360, le=360)
    """Without ``eye``: degrees about the up axis from the front view, 90 is the right-hand view;
    default 0."""
    elevation: float = Field(20.0, ge=-90, le=90)
    """Without ``eye``: degrees above the horizontal, 90 looks straight down; default 20."""
    distance: float | None = Field(None, gt=0)
    """Without ``eye``: distance from the target (scan units); default: the whole model fills the view."""
    projection: Literal["perspective", "orthographic"] = "perspective"
    """"perspective" (default) or "orthographic" (no foreshortening, for elevations; it shows the height
    a perspective view shows at the target's distance)."""
    fov: float = Field(30.0, ge=1, le=120)
    """Vertical field of view in degrees; default 30. Wider shows more around the target, more distorted."""
    visible: tuple[str, ...] = ()
    """Segment ids drawn solid; default none listed: every segment not ghosted."""
    ghosted: tuple[str, ...] = ()
    """Segment ids drawn see-through (at ``pdf.ghost_opacity``); default none. Segments in neither list
    are hidden when ``visible`` is given."""
    render_mode: Literal["solid", "transparent", "wireframe", "solid-wireframe"] = "solid"
    """How surfaces are drawn: "solid" (default), "transparent", "wireframe" or "solid-wireframe"
    (edges over the surface, to show the mesh's density)."""

    @field_validator("id")
    @classmethod
    def _free_id(cls, value: str) -> str:
        if value in RESERVED_VIEW_IDS or value.startswith(RESERVED_VIEW_PREFIXES):
            raise ValueError(f"{value!r} is the name of a view the build makes; choose another id")
        return value

    @model_validator(mode="after")
    def _segments(self) -> NamedViewSpec:
        both = sorted(set(self.visible) & set(self.ghosted))
        if both:
            raise ValueError(f"ghosted: {', '.join(both)} also listed in visible")
        if self.eye is not None and self.target is not None and self.eye == self.target:
            raise ValueError("eye: must differ from target")
        return self


class SectionSpec(_Section):
    """A section plane: the exact cut of the surface, drawn to scale (SVG, DXF) and measured
    (``report/sections.json``). Give ``axis`` and ``offset``, or ``point`` and ``normal``, or three
    ``points``."""

    id: str = Field(pattern=_SLUG.pattern, max_length=64)
    """Stable ASCII id (required); names the drawing files ``drawings/<id>.svg`` and ``.dxf``."""
    title: str = Field(min_length=1)
    """The drawing's title (required)."""
    axis: Literal["x", "y", "z"] | None = None
    """With ``offset``: the plane across this axis (z for a horizontal section when z is up); default none."""
    offset: float | None = None
    """With ``axis``: where the plane crosses it (scan units, the file's coordinates); default none."""
    point: Vector | None = None
    """With ``normal``: a point of the plane (file coordinates); default none."""
    normal: Vector | None = None
    """With ``point``: the plane's normal, pointing towards the viewer of the drawing; default none."""
    points: tuple[Vector, Vector, Vector] | None = None
    """Three points of the plane (file coordinates; the normal by the right-hand rule); default none."""
    thickness: float = Field(0.0, ge=0)
    """Depth of the slab seen beyond the cut (scan units): the surface up to this far behind the plane is
    drawn shaded under the cut lines, as in a thick section; default 0: the cut alone."""

    @model_validator(mode="after")
    def _one_plane(self) -> SectionSpec:
        given = [name for name, ok in (("axis and offset", self.axis is not None or self.offset is not None),
                                       ("point and normal", self.point is not None or self.normal is not None),
                                       ("points", self.points is not None)) if ok]
        if len(given) != 1:
            raise ValueError("give exactly one of: axis and offset, point and normal, three points"
                             + (f" (got {' and '.join(given)})" if given else ""))
        if given == ["axis and offset"] and (self.axis is None or self.offset is None):
            raise ValueError("axis and offset go together: give both")
        if given == ["point and normal"] and (self.point is None or self.normal is None):
            raise ValueError("point and normal go together: give both")
        if self.normal is not None and not sum(c * c for c in self.normal) > 0:
            raise ValueError("normal: must not be the zero vector")
        if self.points is not None:
            a, b, c = (tuple(p) for p in self.points)
            ab = [b[i] - a[i] for i in range(3)]
            ac = [c[i] - a[i] for i in range(3)]
            cross = (ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0])
            if not sum(v * v for v in cross) > 0:
                raise ValueError("points: the three points lie on one line; they do not make a plane")
        return self


ELEVATION_SIDES = ("front", "back", "left", "right", "top", "bottom")
"""The sides an elevation looks at, named as the build's views (from the up axis and the front)."""


class ElevationSpec(_Section):
    """An orthographic drawing of one side of the object at print resolution: ``drawings/<id>.png`` at
    ``drawings.scale`` and ``drawings.dpi``, with a scale bar and an up (or north) arrow."""

    id: str = Field(pattern=_SLUG.pattern, max_length=64)
    """Stable ASCII id (required); names the file ``drawings/<id>.png``."""
    title: str = Field(min_length=1)
    """The drawing's title (required)."""
    side: Literal["front", "back", "left", "right", "top", "bottom"] = "front"
    """The side seen, as the build's views name them ("top" is the plan); default "front"."""


DRAWING_SCALES = (1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000)
"""The scales (1:n) ``drawings.scale = "auto"`` chooses from."""


class DrawingSettings(_Section):
    """Measured drawings: the sections' SVG and DXF files."""

    scale: str = "auto"
    """The drawing scale, e.g. "1:10" or "1:20"; "auto" (default): the largest of the usual scales at which
    each drawing fits ``sheet``. A larger scale shows more detail on a larger sheet."""
    sheet: tuple[float, float] = (174.0, 235.0)
    """The largest drawing area (width, height) in mm that "auto" fits, title block included; default the
    PDF page's (``style.page_size``; A4: 174 x 235), so every drawing prints there at its scale. Larger
    sheets allow larger scales; the PDF then shows such a drawing reduced."""
    line_width: float = Field(0.35, gt=0, le=5)
    """Width of the cut lines in millimetres on paper; default 0.35 (ISO 128's thick line for cuts)."""
    dpi: int = Field(300, ge=50, le=1200)
    """Print resolution of the elevations, in pixels per inch of paper at the drawing scale; default 300.
    Doubling it takes four times the pixels, bytes and rendering time."""
    default_elevations: bool = False
    """Without [[elevations]]: draw the front, back, left, right and top; default off (each takes seconds
    at print resolution)."""

    @field_validator("scale")
    @classmethod
    def _scale(cls, value: str) -> str:
        if value != "auto" and not re.fullmatch(r"1:[1-9][0-9]{0,5}", value):
            raise ValueError('must be "auto" or "1:n" (e.g. "1:10", "1:20")')
        return value

    @field_validator("sheet")
    @classmethod
    def _sheet(cls, value: tuple[float, float]) -> tuple[float, float]:
        if not all(50 <= v <= 5000 for v in value):
            raise ValueError("each side must be 50 to 5000 millimetres")
        return value

    @property
    def denominator(self) -> int | None:
        """n of "1:n", or None for "auto"."""
        return None if self.scale == "auto" else int(self.scale.split(":")[1])


REPORT_PARTS = ("chapters", "model", "segments", "annotations", "views", "tours", "drawings", "deviation",
                "provenance", "paradata", "rights", "help")
"""The parts of the report, in their default order; "chapters" are the office's own; "paradata" (the
processing-and-evidence page) is written only while ``[paradata] enabled``."""


class ChapterSpec(_Section):
    """One chapter file with the language it is written in."""

    path: str = Field(min_length=1)
    """The Markdown file, relative to the project file (required)."""
    language: str = Field("", pattern=r"^(|[a-z]{2,3}(-[A-Za-z0-9]{1,8})*)$")
    """Its language as a BCP 47 tag ("fr", "de-CH"); default empty: the object's ``language``."""


class ReportSettings(_Section):
    """The office's own report: Markdown chapters and the order of the parts the build writes."""

    chapters: tuple[ChapterSpec, ...] = ()
    """Markdown chapters (CommonMark with tables and footnotes), in order: paths relative to the project
    file, or tables {path, language}; default none. ``![caption](view:<id>)`` makes a figure of a view."""
    parts: tuple[Literal["chapters", "model", "segments", "annotations", "views", "tours", "drawings",
                         "deviation", "provenance", "paradata", "rights", "help"], ...] = REPORT_PARTS
    """Which parts the PDF and the page's report show, in this order, after the cover; default all, the
    chapters first. A part left out is not written ("model", the 3D view, is always kept)."""
    figure_width: float = Field(150.0, ge=30, le=400)
    """Width of a figure on paper, in millimetres; default 150 (the text width of an A4 page)."""
    figure_dpi: int = Field(300, ge=72, le=1200)
    """Print resolution of the figures rendered from views, in pixels per inch; default 300. Doubling it
    takes four times the pixels, bytes and rendering time."""

    @field_validator("chapters", mode="before")
    @classmethod
    def _paths(cls, value):
        if isinstance(value, (list, tuple)):
            return [{"path": item} if isinstance(item, str) else item for item in value]
        return value

    @field_validator("parts")
    @classmethod
    def _parts(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        dupes = _repeated(list(value))
        if dupes:
            raise ValueError(f"each part at most once; repeated: {', '.join(dupes)}")
        if "model" not in value:
            raise ValueError('"model" (the page with the 3D view) cannot be left out')
        return value


class TourStepSpec(_Section):
    """One step of a tour: a view and what the guide says there."""

    view: str = Field(min_length=1)
    """The view shown (a [[views]] id, an annotation's "note-<id>", or default, front, back, left,
    right, top; required)."""
    caption: str = ""
    """What the step says (the annotation Markdown subset); default empty."""
    visible: tuple[str, ...] | None = None
    """Segment ids shown in this step; default: as the view shows them."""

    _markup = field_validator("caption")(lambda cls, value: _check_markup(value))


class TourSpec(_Section):
    """A guided tour: steps the page plays one after the other and the PDF lists as a view sequence."""

    id: str = Field(pattern=_SLUG.pattern, max_length=64)
    """Stable ASCII id (required)."""
    title: str = Field(min_length=1)
    """The tour's name (required)."""
    steps: tuple[TourStepSpec, ...] = Field(min_length=1)
    """The steps in order (at least one)."""


class StyleSettings(_Section):
    """House style: the office's logo, colour, fonts, running text and page size, in the PDF and the page."""

    logo: str = ""
    """A PNG or JPEG logo (relative to the project file) on the cover and the page's header; default none."""
    accent: str = Field("#1f4e79", pattern=r"^#[0-9a-fA-F]{6}$")
    """Accent colour of headings, rules and links, as #rrggbb; default "#1f4e79" (dark blue)."""
    body_font: str = ""
    """A TrueType or OpenType font file for the text (embedded in the PDF and the page); default: the
    bundled DejaVu Sans. On the latex engine a font of your own needs lualatex."""
    body_font_bold: str = ""
    """The bold face of ``body_font``; default: ``body_font`` itself (no separate bold)."""
    heading_font: str = ""
    """A TrueType or OpenType font file for headings; default: the body's bold."""
    header: str = ""
    """Text at the top of every page after the cover; default empty."""
    footer: str = ""
    """Text at the foot of every page after the cover, beside the page number; default empty."""
    page_size: Literal["A4", "Letter", "A3"] = "A4"
    """Paper size of the PDF; default "A4"."""
    templates: str = ""
    """A folder of templates overriding ours by name (report.tex, page.html.j2; jinja2 blocks cover,
    chapter, figure, tables, footer), relative to the project file; default none."""


class AutoSegmentationSettings(_Section):
    """``publisher segment``: proposals for a person to name and edit."""

    method: Literal["planes", "regions", "components"] = "planes"
    """"planes" (default): principal planes by RANSAC (walls, floors, facets); "regions": region growing
    on face normals (parts meet at creases); "components": connected pieces."""
    max_planes: int = Field(12, ge=1, le=64)
    """planes: how many planes to look for at most; default 12. More finds smaller facets, slower."""
    distance: float = Field(0.01, gt=0, le=0.5)
    """planes: inlier distance as a fraction of the bounding-box diagonal; default 0.01. Larger takes
    rougher surfaces into a plane."""
    max_angle: float = Field(20.0, gt=0, le=90)
    """planes: largest angle (degrees) between an inlier face's normal and the plane's; regions: twice
    the largest turn of the normal across an edge inside a region; default 20. Larger: fewer, bigger parts."""
    min_share: float = Field(0.01, ge=0, le=0.5)
    """Parts with less of the surface area join the "rest" part; default 0.01."""
    iterations: int = Field(400, ge=10, le=100_000)
    """planes: RANSAC hypotheses per plane; default 400. More finds better planes, slower."""
    seed: int = 0
    """Random seed; default 0 (the same seed gives the same proposal)."""


class SegmentationSettings(_Section):
    """How segments are made and kept through the levels of detail."""

    auto: AutoSegmentationSettings = AutoSegmentationSettings()
    """Settings of automatic proposals (``publisher segment``)."""

    attribute: str = "label"
    """The input's label attribute for segments chosen by ``labels``: per-face labels, or the name of a
    per-vertex scalar field (e.g. CloudCompare's "scalar_Classification"); default "label"."""
    cut: bool = True
    """Cut faces exactly on the planes of halfspace and band rules; default on. Off keeps whole faces:
    borders follow the triangles (ragged)."""
    borders: Literal["exact", "follow"] = "exact"
    """"exact" (default): every level keeps the full mesh's segment borders vertex for vertex (no
    cracks; borders cost faces at low levels); "follow": the whole mesh is decimated at once and borders
    follow the faces (no cracks either; ragged borders)."""


class OutputSettings(_Section):
    """What the build writes."""

    lod_meshes: tuple[Literal["ply", "glb"], ...] = ("ply", "glb")
    """Mesh files written for every level under ``lods/``; default both: "ply" (binary PLY naming its
    texture file) and "glb" (glTF 2.0 binary, texture embedded, one node per segment)."""
    redistribution: Literal["auto", "allowed", "forbidden"] = "auto"
    """Whether the level meshes (``lods/``) may be handed on; "auto" (default) decides from
    ``object.licence`` (withheld for In Copyright statements, "LicenseRef-" and "NOASSERTION"); the PDF
    and HTML deliverables are written either way."""
    report: bool = True
    """Write ``report/`` (deviation and sizes as JSON, CSV and Markdown); default on."""
    bag: bool = False
    """Package the output folder as a BagIt bag (payload under ``data/``, rights and identifier in
    ``bag-info.txt``); default off (``publisher build --bag`` turns it on)."""


_SIZE_HINT = "write e.g. 10MB, 9.5 MB, 800kB, 25MiB or a number of bytes"


class BudgetSettings(_Section):
    """A size budget for the e-mail deliverable ``<id>-email.zip`` (the single-file page, zipped)."""

    email: ByteSize | None = None
    """Largest size of the e-mail zip: bytes, or "10MB", "9.5 MB", "800kB" (powers of 1000), "25MiB"
    (of 1024); the build carries the largest level, then texture size, that fits. Default unset: no
    budget (``publisher build --budget`` sets it)."""

    @field_validator("email", mode="wrap")
    @classmethod
    def _size(cls, value, handler: ValidatorFunctionWrapHandler):
        # ByteSize would take True as 1 byte and truncate 9.5; a ValueError, as pydantic reports those
        if isinstance(value, (bool, float)):
            raise ValueError(f"not a size: {value!r} ({_SIZE_HINT})")
        try:
            size = handler(value)
        except ValidationError:
            raise ValueError(f"not a size: {value!r} ({_SIZE_HINT})") from None
        if size is not None and size < 1:
            raise ValueError("must be a positive size")
        return size


class LimitsSettings(_Section):
    """What a build may use of the machine it runs on."""

    memory: str = "75%"
    """The most memory a build may use: a share of the computer's ("75%") or a size ("8GB", "12GiB");
    default "75%". A build whose plan needs more stops before it starts, saying what would fit; a higher
    limit leaves less to the rest of the machine."""

    @field_validator("memory")
    @classmethod
    def _memory(cls, value: str) -> str:
        text = value.strip()
        if text.endswith("%"):
            try:
                share = float(text[:-1])
            except ValueError:
                raise ValueError(f"not a share: {value!r} (write e.g. 75%)") from None
            if not 0 < share <= 100:
                raise ValueError(f"{value!r} is not a share between 0 and 100 %")
            return text
        try:
            size = TypeAdapter(ByteSize).validate_python(text)
        except ValidationError:
            raise ValueError(f"not a share or a size: {value!r} (write e.g. 75% or 8GB)") from None
        if size < 1:
            raise ValueError("must be a positive size")
        return text

    def memory_bytes(self, machine: int) -> int:
        """The limit in bytes on a machine with ``machine`` bytes of memory."""
        text = self.memory.strip()
        if text.endswith("%"):
            return int(machine * float(text[:-1]) / 100)
        return int(TypeAdapter(ByteSize).validate_python(text))


class RecordsSettings(_Section):
    """The standard records under ``records/``: Dublin Core, Europeana EDM, a IIIF Presentation 4 manifest
    and a Smithsonian Voyager scene, for archives and aggregators."""

    enabled: bool = True
    """Write ``records/``; default on. Off saves the build a second model file and a preview image."""
    base_url: str = ""
    """The public http(s) address the output folder will be published at (ending in /); the records'
    links are made from it. Default empty: edm.xml and the IIIF manifest, which need web addresses, are
    left out (edm.xml is written when ``is_shown_at`` or ``is_shown_by`` is given)."""
    is_shown_at: str = ""
    """EDM's edm:isShownAt: the web page showing the object in context; default empty: ``<id>.html``
    under ``base_url``."""
    is_shown_by: str = ""
    """EDM's edm:isShownBy: the 3D model itself (or an embeddable viewer's oEmbed address); default
    empty: the records' GLB under ``base_url`` (none when the licence withholds the meshes)."""
    preview: str = ""
    """EDM's edm:object: a 2D preview image for search results; default empty: ``records/preview.jpg``
    (rendered from the default view) under ``base_url``."""
    data_provider: str = ""
    """EDM's edm:dataProvider: who provides the data; default empty: ``object.institution``, else
    ``object.attribution``."""
    provider: str = ""
    """EDM's edm:provider: the aggregator that delivers the record to Europeana; default empty: the data
    provider (an institution that delivers its records itself)."""
    rights: str = "auto"
    """The rights statement URI of EDM's edm:rights and IIIF's rights; "auto" (default) derives it from
    ``object.licence`` (Creative Commons and rightsstatements.org URIs). Give one when the licence has no
    such statement (an SPDX licence other than CC): EDM accepts only those."""
    language: str = Field("en", pattern=r"^[a-z]{2,3}(-[A-Za-z0-9]{1,8})*$")
    """BCP 47 tag of the language the title, description and annotation texts are written in (the
    records' xml:lang and IIIF language maps); default "en"."""
    level: str = "auto"
    """Level of detail of the Voyager scene's and the IIIF manifest's model; "auto" (default): the page's
    largest level, else the largest with at most ``html.max_faces`` faces. Larger is finer and slower to open."""

    @field_validator("base_url", "is_shown_at", "is_shown_by", "preview")
    @classmethod
    def _web_address(cls, value: str) -> str:
        if value and not re.match(r"^https?://[^\s/?#]+[^\s]*$", value):
            raise ValueError("must be an http:// or https:// address")
        return value

    @field_validator("rights")
    @classmethod
    def _rights(cls, value: str) -> str:
        from .records.rights import europeana_rights

        if value != "auto" and europeana_rights(value) is None:
            raise ValueError("must be a Creative Commons licence or Public Domain Mark URI, or a rightsstatements.org "
                             "statement Europeana accepts (InC, InC-EDU, InC-OW-EU, NoC-NC, NoC-OKLR, CNE), "
                             "or \"auto\"")
        return value


class ParadataSettings(_Section):
    """``records/paradata.json``: how the model was made (acquisition, every processing step with its
    software and settings, the deviation figures) and what is evidence or hypothesis, and who decided."""

    enabled: bool = True
    """Write ``records/paradata.json``; default on."""
    author: str = ""
    """Who chose this build's settings and judged the segments' evidence; default empty: the object's
    creators."""
    default_evidence: Literal["surveyed", "restored", "reconstructed", "hypothesis"] = "surveyed"
    """The evidence of segments that give none; default "surveyed" (a scan measures what stands)."""


class Project(_Section):
    """A whole project file."""

    object: ObjectMetadata
    """The heritage object and its rights."""
    inputs: tuple[InputFile, ...] = ()
    """The scan files; default none (then every segment has its own input file)."""
    units: Literal["m", "cm", "mm", "in", "ft", "unknown"] = "unknown"
    """Units of the scan's coordinates; default "unknown" (lengths are then given in "units")."""
    up_axis: Literal["auto", "x", "y", "z", "-x", "-y", "-z"] = "auto"
    """The axis that points up in the scan; default "auto": estimated from the geometry after ingest
    (base, open side, normals, the file's hints), keeping the format's convention with a warning when
    unsure. A fixed axis skips the estimate and its warning."""
    reconstruct: ReconstructionSettings = ReconstructionSettings()
    """Point cloud reconstruction settings."""
    segments: tuple[SegmentSpec, ...] = ()
    """The object's named parts, in order of precedence (the first segment whose rule takes a face gets
    it); default none: the whole model is one segment."""
    segmentation: SegmentationSettings = SegmentationSettings()
    """Segmentation settings."""
    views: tuple[NamedViewSpec, ...] = ()
    """Named cameras (``[[views]]``), in the order the view menus list them; default none (the build's
    own views: default, front, back, left, right, top)."""
    annotations: tuple[AnnotationSpec, ...] = ()
    """Observations at places on the object (``[[annotations]]``), numbered in this order; default none."""
    sections: tuple[SectionSpec, ...] = ()
    """Section planes (``[[sections]]``), each cut exactly and drawn to scale; default none."""
    elevations: tuple[ElevationSpec, ...] = ()
    """Orthographic elevations and plans (``[[elevations]]``) at print resolution; default none (see
    ``drawings.default_elevations``)."""
    drawings: DrawingSettings = DrawingSettings()
    """How the sections are drawn."""
    report: ReportSettings = ReportSettings()
    """The office's chapters and the order of the report's parts."""
    tours: tuple[TourSpec, ...] = ()
    """Guided tours (``[[tours]]``): steps through views with captions; default none."""
    style: StyleSettings = StyleSettings()
    """House style of the PDF and the page."""
    lods: LodSettings = LodSettings()
    """Levels of detail."""
    texture: TextureSettings = TextureSettings()
    """Texture atlas and baking."""
    html: HtmlSettings = HtmlSettings()
    """The offline WebGL bundle."""
    pdf: PdfSettings = PdfSettings()
    """The 3D PDF report."""
    outputs: OutputSettings = OutputSettings()
    """Outputs."""
    budget: BudgetSettings = BudgetSettings()
    """Size budget of the e-mail deliverable."""
    limits: LimitsSettings = LimitsSettings()
    """What the build may use of the machine (memory)."""
    records: RecordsSettings = RecordsSettings()
    """Standard records (Dublin Core, EDM, IIIF, Voyager)."""
    paradata: ParadataSettings = ParadataSettings()
    """How the model was made, and what is evidence or hypothesis."""
    base_dir: Path = Path(".")
    """Folder the input paths are relative to (set from the project file's location, not written)."""

    def input_paths(self) -> list[Path]:
        """The files to read: the inputs, or each segment's own file, in order."""
        if self.segments and self.segments[0].input is not None:
            return [self.base_dir / seg.input for seg in self.segments]
        return [(self.base_dir / item.path) for item in self.inputs]

    def with_overrides(self, *, threads: int | None = None, pdf_engine: str | None = None,
                       budget: str | int | None = None, bag: bool = False) -> Project:
        """This project with the command line's overrides (None or False: the file's own setting):
        ``reconstruct.threads``, ``pdf.engine``, ``budget.email`` and ``outputs.bag``. Every check of
        the file runs again; a bad value is a :class:`ConfigError` naming its flag."""
        sections = {name: getattr(self, name) for name in type(self).model_fields}
        changes = (("--threads", "reconstruct", "threads", threads),
                   ("--pdf-engine", "pdf", "engine", pdf_engine),
                   ("--budget", "budget", "email", budget),
                   ("--bag", "outputs", "bag", bag or None))
        given = [(flag, name, key, value) for flag, name, key, value in changes if value is not None]
        for flag, name, key, value in given:
            section = sections[name]
            try:
                sections[name] = type(section).model_validate({**dict(section), key: value})
            except ValidationError as exc:
                raise ConfigError(_located(exc.errors()[0])[1], where=flag) from None
        try:
            return type(self).model_validate(sections)
        except ValidationError as exc:
            where, text = _located(exc.errors()[0])
            raise ConfigError(f"{where}: {text}", where=" ".join(flag for flag, *_ in given)) from None

    @model_validator(mode="before")
    @classmethod
    def _sheet_follows_the_page(cls, data):
        """Without ``drawings.sheet``, the drawing sheet is the PDF page's drawing area (``style.page_size``)."""
        if not isinstance(data, dict):
            return data
        style, drawings = data.get("style") or {}, data.get("drawings") or {}
        size = style.get("page_size") if isinstance(style, dict) else None
        if size in PAGE_SIZES_MM and isinstance(drawings, dict) and "sheet" not in drawings:
            data = {**data, "drawings": {**drawings, "sheet": drawing_area(size)}}
        return data

    @model_validator(mode="after")
    def _inputs(self) -> Project:
        per_segment = bool(self.segments) and self.segments[0].input is not None
        if per_segment and self.inputs:
            raise ValueError("inputs: give either [[inputs]] or one input per segment, not both")
        if not per_segment and not self.inputs:
            raise ValueError("inputs: no input; add an [[inputs]] entry with a path")
        if self.budget.email is not None and not self.html.enabled:
            raise ValueError("budget.email: the budget is for the HTML e-mail zip, but html.enabled is false")
        return self

    @model_validator(mode="after")
    def _level_names(self) -> Project:
        names = self.lods.names
        if self.html.lods != "auto":
            missing = [name for name in self.html.lods if name not in names]
            if missing:
                raise ValueError(f"html.lods: no level named {', '.join(missing)} "
                                 f"(levels: {', '.join(names)})")
        if self.pdf.lod != "auto" and self.pdf.lod not in names:
            raise ValueError(f"pdf.lod: no level named {self.pdf.lod} (levels: {', '.join(names)})")
        return self

    @model_validator(mode="after")
    def _sections(self) -> Project:
        drawings = [*(s.id for s in self.sections), *(e.id for e in self.elevations)]
        dupes = _repeated(drawings)
        if dupes:
            raise ValueError(f"sections: ids of sections and elevations must be unique (they name "
                             f"drawings/<id>.*); repeated: {', '.join(dupes)}")
        drawn = self.sections or self.elevations or self.drawings.default_elevations
        if drawn and self.units == "unknown":
            raise ValueError('units: drawings are to scale, so the scan\'s units must be given (not "unknown")')
        return self

    @model_validator(mode="after")
    def _annotations(self) -> Project:
        for kind, items in (("views", self.views), ("annotations", self.annotations)):
            dupes = _repeated([item.id for item in items])
            if dupes:
                raise ValueError(f"{kind}: ids must be unique; repeated: {', '.join(dupes)}")
        segments = {seg.id for seg in self.segments} or {"model"}
        views = {view.id for view in self.views}
        if self.annotations:
            taken = sorted(s for s in segments if s == ANNOTATION_GROUP or s.startswith("note-"))
            if taken:
                raise ValueError(f"segments: {', '.join(taken)}: with annotations, segment ids may not be "
                                 f"\"{ANNOTATION_GROUP}\" or start with \"note-\" (the 3D model's annotation "
                                 "markers are named so)")
        for i, view in enumerate(self.views):
            for key in ("visible", "ghosted"):
                unknown = [s for s in getattr(view, key) if s not in segments]
                if unknown:
                    raise ValueError(f"views.{i}.{key}: no segment {', '.join(unknown)} "
                                     f"(segments: {', '.join(sorted(segments))})")
        for i, note in enumerate(self.annotations):
            if note.segment is not None and note.segment not in segments:
                raise ValueError(f"annotations.{i}.segment: no segment {note.segment} "
                                 f"(segments: {', '.join(sorted(segments))})")
            if note.view is not None and note.view not in views:
                known = ", ".join(sorted(views)) or "none: add [[views]]"
                raise ValueError(f"annotations.{i}.view: no view {note.view} (views: {known})")
            if note.image is not None:
                problem = _image_problem(self.base_dir / note.image.path)
                if problem:
                    raise ValueError(f"annotations.{i}.image.path: {note.image.path}: {problem}")
        return self

    def view_ids(self) -> tuple[str, ...]:
        """Every view a tour step or a chapter may show: the named views, each annotation's "note-<id>"
        and the build's own (default, front, back, left, right, top)."""
        return (*(v.id for v in self.views), *(f"note-{a.id}" for a in self.annotations),
                *(v for v in RESERVED_VIEW_IDS if v != "all"))

    @model_validator(mode="after")
    def _report(self) -> Project:
        dupes = _repeated([tour.id for tour in self.tours])
        if dupes:
            raise ValueError(f"tours: ids must be unique; repeated: {', '.join(dupes)}")
        views = set(self.view_ids())
        segments = {seg.id for seg in self.segments} or {"model"}
        for i, tour in enumerate(self.tours):
            for j, step in enumerate(tour.steps):
                if step.view not in views:
                    raise ValueError(f"tours.{i}.steps.{j}.view: no view {step.view} "
                                     f"(views: {', '.join(sorted(views))})")
                unknown = [s for s in step.visible or () if s not in segments]
                if unknown:
                    raise ValueError(f"tours.{i}.steps.{j}.visible: no segment {', '.join(unknown)} "
                                     f"(segments: {', '.join(sorted(segments))})")
        style = self.style
        if style.logo:
            problem = _image_problem(self.base_dir / style.logo)
            if problem:
                raise ValueError(f"style.logo: {style.logo}: {problem}")
        for key in ("body_font", "body_font_bold", "heading_font"):
            name = getattr(style, key)
            if name:
                problem = font_problem(self.base_dir / name)
                if problem:
                    raise ValueError(f"style.{key}: {name}: {problem}")
        if style.body_font_bold and not style.body_font:
            raise ValueError("style.body_font_bold: give body_font too (the bold face of which font?)")
        if style.templates and not (self.base_dir / style.templates).is_dir():
            raise ValueError(f"style.templates: {style.templates}: no such folder")
        if (style.body_font or style.heading_font) and self.pdf.tex_engine == "pdflatex":
            raise ValueError("pdf.tex_engine: pdflatex cannot embed the fonts of [style]; use lualatex or auto")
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
        by_rule = [seg.id for seg in segments if seg.selector == "rule"]
        by_labels = [seg.id for seg in segments if seg.selector == "labels"]
        if by_rule and by_labels:
            raise ValueError(f"mixes rules ({', '.join(by_rule)}) and label tables ({', '.join(by_labels)}); "
                             "choose the faces one way")
        seen: dict[int, str] = {}
        for seg in segments:
            for label in seg.labels:
                if label in seen:
                    raise ValueError(f"label {label} is given to both {seen[label]} and {seg.id}")
                seen[label] = seg.id
        return segments


def _image_problem(path: Path) -> str:
    """Why ``path`` is not a photo an annotation can carry ("" when it is a JPEG or PNG file)."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(8)
    except FileNotFoundError:
        return "no such file"
    except IsADirectoryError:
        return "is a folder, expected a JPEG or PNG file"
    except OSError as exc:
        return f"cannot read: {exc.strerror}"
    if head.startswith(b"\xff\xd8\xff") or head == b"\x89PNG\r\n\x1a\n":
        return ""
    return "not a JPEG or PNG file"


FONT_SIGNATURES = {b"\x00\x01\x00\x00": "TrueType", b"true": "TrueType", b"OTTO": "OpenType (CFF)"}
"""The first four bytes of a font file the deliverables can embed, and what it is."""


def font_problem(path: Path) -> str:
    """Why ``path`` is not a font file the deliverables can embed ("" when it is TrueType or OpenType)."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(4)
    except FileNotFoundError:
        return "no such file"
    except IsADirectoryError:
        return "is a folder, expected a .ttf or .otf font file"
    except OSError as exc:
        return f"cannot read: {exc.strerror}"
    if head in FONT_SIGNATURES:
        return ""
    if head in (b"wOFF", b"wOF2"):
        return "a WOFF web font; give the .ttf or .otf file it was made from"
    return "not a TrueType or OpenType font file"


def _dotted(loc: tuple) -> str:
    return ".".join(str(part) for part in loc) or "(top level)"


def _message(error: dict) -> str:
    text = error["msg"]
    text = text.removeprefix("Value error, ")
    if error["type"] == "extra_forbidden":
        text = "unknown option"
    elif error["type"] == "missing":
        text = "required option is missing"
    return text


def _located(error: dict) -> tuple[str, str]:
    """(dotted field, message) of one pydantic error; a check across several options names its field
    as a "field: " prefix of its message."""
    where, text = _dotted(error["loc"]), _message(error)
    match = re.match(r"^([a-z_][a-z0-9_.]*): (.*)$", text, re.DOTALL)
    if match and error["type"] == "value_error":
        field, text = match.groups()
        where = f"{where}.{field}" if error["loc"] else field
    return where, text


def _warn_attribution(project: Project, source: Path) -> None:
    licence = project.object.licence
    if not project.object.attribution.strip() and requires_attribution(licence):
        warnings.warn(f"{source}: object.attribution: {licence} requires attribution, but attribution is "
                      "empty; give the credit line", PublisherWarning, stacklevel=3)


def project_from_dict(data: dict, *, source: Path, base_dir: Path | None = None) -> Project:
    """Validate an already-parsed project; errors name ``source`` and the dotted field."""
    if "base_dir" in data:
        raise ConfigError("unknown option", path=source, where="base_dir")
    try:
        project = Project.model_validate({**data, "base_dir": base_dir or source.parent})
    except ValidationError as exc:
        first = exc.errors()[0]
        where, text = _located(first)
        extra = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        got = first.get("input")
        quiet = first["type"] in ("missing", "extra_forbidden") or isinstance(got, (dict, list, tuple))
        shown = "" if quiet else f", got {got!r:.60}"
        raise ConfigError(f"{text}{shown}{extra}", path=source, where=where) from None
    _warn_attribution(project, source)
    return project


def read_utf8(path: Path) -> str:
    """The text of a file the user wrote (a project file, a chapter); a ConfigError naming it when it is
    missing, unreadable or not UTF-8."""
    try:
        return Path(path).read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ConfigError("no such file", path=path) from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"not UTF-8 text (byte {exc.start})", path=path) from None
    except OSError as exc:
        raise ConfigError(f"cannot read: {exc.strerror}", path=path) from None


def load_project(path: str | Path) -> Project:
    """Read and validate a project file."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError("is a folder, expected a project file (publisher.toml)", path=path)
    text = read_utf8(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"not valid TOML: {exc}", path=path) from None
    return project_from_dict(data, source=path, base_dir=path.resolve().parent)
