"""Fixtures of the PDF builder tests: small generated segmented meshes and publications built from them.

Imported by tests/builders/test_pdf*.py (``from conftest_pdf import ...``); nothing here is a pytest
hook, so the other builders' tests in this folder are not affected.
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pikepdf

from publisher.config import project_from_dict
from publisher.model import Deviation, Link, Lod, Mesh, Segment
from publisher.publication import Publication
from publisher.report import DeviationRow
from publisher.views import standard_views

ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts" / "pdf"

SEGMENTS = (
    Segment(code=0, id="base", name="Base", description="Square plinth and torus", colour=(200, 80, 60),
            material="Marble", period="2nd century BC", links=(Link("Catalogue", "https://example.org/cat?id=1&x=2#b"),)),
    Segment(code=1, id="shaft", name="Shaft", description="Fluted shaft", colour=(90, 150, 70), material="Marble",
            links=(Link("DOI", "doi:10.1234/abc"),)),
    Segment(code=2, id="capital", name="Capital", description="Echinus and abacus", colour=(60, 90, 200)),
)


def column_mesh(n_theta: int = 48, n_z: int = 36, height: float = 3.0) -> Mesh:
    """A closed-ish surface of revolution with three labelled bands and per-vertex colour.

    vertices (n_theta * n_z, 3) float64; labels (m,) int32 in {0, 1, 2} by height band.
    """
    z = np.linspace(0.0, height, n_z)
    theta = np.linspace(0, 2 * np.pi, n_theta, endpoint=False)
    t, zz = np.meshgrid(theta, z)
    r = 0.3 + 0.1 * (zz < 0.4) + 0.12 * (zz > 2.6) + 0.01 * np.cos(20 * t) * ((zz >= 0.4) & (zz <= 2.6))
    v = np.stack([r * np.cos(t), r * np.sin(t), zz], axis=-1).reshape(-1, 3)
    i = np.arange(n_z - 1)[:, None] * n_theta
    j = np.arange(n_theta)[None, :]
    a, b = (i + j).ravel(), (i + (j + 1) % n_theta).ravel()
    c, d = a + n_theta, b + n_theta
    faces = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.int32)
    fz = v[faces, 2].mean(axis=1)
    labels = np.where(fz < 0.4, 0, np.where(fz > 2.6, 2, 1)).astype(np.int32)
    shade = (160 + 60 * np.sin(v[:, 2] * 3) * np.cos(np.arctan2(v[:, 1], v[:, 0]) * 3)).clip(0, 255)
    colors = np.stack([shade, shade * 0.9, shade * 0.75, np.full(len(v), 255)], 1).astype(np.uint8)
    return Mesh(vertices=v, faces=faces, colors=colors, labels=labels)


def project(**object_fields):
    """A validated Project; ``pdf=dict(...)`` sets [pdf] options, other keywords [object] fields."""
    pdf = object_fields.pop("pdf", {})
    acquisition = object_fields.pop("acquisition", {"method": "photogrammetry", "instrument": "Nikon D850",
                                                    "date": "2024-05-02", "notes": "212 images"})
    obj = {"title": "Test column", "identifier": "test-column", "licence": "CC-BY-4.0",
           "institution": "Museo di prova", "creators": ["Ada Rossi", "Jean Dupont"], "date": "2025",
           "description": "A small generated column.", "attribution": "Museo di prova, CC BY 4.0",
           "acquisition": acquisition, **object_fields}
    return project_from_dict({"units": "m", "up_axis": "z", "object": obj, "inputs": [{"path": "column.ply"}],
                              "pdf": pdf}, source=Path("publisher.toml"))


def publication(mesh: Mesh | None = None, segments=SEGMENTS, **fields) -> Publication:
    """A Publication of ``mesh`` (default :func:`column_mesh`) with one level "full" and a coarser copy."""
    mesh = mesh or column_mesh()
    coarse = column_mesh(24, 18)
    dev = Deviation(0.0, 0.0, 0.0, 0.0, mesh.diagonal(), mesh.n_vertices)
    lods = (Lod("full", mesh, "original", {"faces": mesh.n_faces}, dev),
            Lod("d25", coarse, "quadric", {"ratio": 0.25}, Deviation(0.002, 0.003, 0.01, 0.001, mesh.diagonal(), 100)))
    rows = tuple(DeviationRow(lod.name, lod.method, lod.mesh.n_faces, lod.mesh.n_vertices, 1000 + lod.mesh.n_faces * 15,
                              lod.deviation.mean, lod.deviation.rms, lod.deviation.max, lod.deviation.std,
                              lod.deviation.mean_rel, lod.deviation.rms_rel, lod.deviation.max_rel,
                              lod.deviation.std_rel, False) for lod in lods)
    return Publication(project=project(**fields), origin=np.zeros(3), segments=tuple(segments),
                       views=standard_views(mesh, "z"), lods=lods, deviation=rows,
                       software={"heritage-publisher": "test", "numpy": np.__version__})


def render_pages(pdf_path: Path, out_prefix: Path, dpi: int = 60) -> list[Path]:
    """PNG files of every page of ``pdf_path`` rendered by pdftoppm (``<out_prefix>-<n>.png``)."""
    out_prefix.parent.mkdir(parents=True, exist_ok=True)
    for old in out_prefix.parent.glob(out_prefix.name + "-*.png"):
        old.unlink()
    subprocess.run(["pdftoppm", "-r", str(dpi), "-png", str(pdf_path), str(out_prefix)], check=True,
                   capture_output=True, timeout=120)
    return sorted(out_prefix.parent.glob(out_prefix.name + "-*.png"))


def page_text(pdf_path: Path) -> str:
    return subprocess.run(["pdftotext", str(pdf_path), "-"], check=True, capture_output=True,
                          timeout=60).stdout.decode("utf-8", "replace")


# -- reading the 3D objects back ------------------------------------------------------------------



@dataclass
class Pdf3D:
    """What a PDF's 3D annotation holds, read with pikepdf.

    kind : "RichMedia" (media9) or "3D" (native); u3d : the embedded U3D bytes; page : index of the
    annotation's page; rect : (x0, y0, x1, y1) points; views : /IN -> {node: (visible, opacity)};
    default : /IN of the default view (or its C2W when unnamed); links : view names that link
    annotations or buttons go to (/GoTo3DView /V)
    """

    kind: str
    u3d: bytes
    page: int
    rect: tuple[float, float, float, float]
    views: dict[str, dict[str, tuple[bool, float]]]
    default_c2w: list[float]
    links: list[str] = field(default_factory=list)


def _view_nodes(view) -> dict[str, tuple[bool, float]]:
    return {str(n.N): (bool(n.get("/V", True)), float(n.get("/O", 1))) for n in view.get("/NA", [])}


def _goto_views(action) -> list[str]:
    found = []
    while action is not None:
        if isinstance(action, pikepdf.Array):
            for a in action:
                found += _goto_views(a)
            return found
        if action.get("/S") == "/GoTo3DView":
            found.append(str(action.V))
        action = action.get("/Next")
    return found


def read_3d(path: Path, password: str = "") -> Pdf3D:
    """The 3D annotation of the PDF at ``path`` (exactly one is expected)."""
    with pikepdf.open(path, password=password) as pdf:
        found = []
        links: list[str] = []
        for index, page in enumerate(pdf.pages):
            for annot in page.obj.get("/Annots", []):
                subtype = annot.get("/Subtype")
                if subtype == "/RichMedia":
                    content = annot.RichMediaContent
                    names = list(content.Assets.Names)
                    assets = {str(names[i]): names[i + 1] for i in range(0, len(names), 2)}
                    u3d_name = next(n for n in assets if n.endswith(".u3d"))
                    data = assets[u3d_name].EF.F.read_bytes()
                    views = {str(v.IN): _view_nodes(v) for v in content.Views}
                    default = [float(x) for x in annot.RichMediaSettings.Activation.View.C2W]
                    found.append(Pdf3D("RichMedia", data, index, tuple(float(x) for x in annot.Rect), views, default))
                elif subtype == "/3D":
                    stream = annot["/3DD"]
                    views = {str(v.IN): _view_nodes(v) for v in stream.VA}
                    default = [float(x) for x in stream.VA[int(annot.get("/3DV", stream.get("/DV", 0)))].C2W]
                    found.append(Pdf3D("3D", stream.read_bytes(), index, tuple(float(x) for x in annot.Rect), views,
                                       default))
                if "/A" in annot:
                    links += _goto_views(annot.A)
        assert len(found) == 1, f"expected one 3D annotation, found {len(found)}"
        found[0].links = links
        return found[0]
