"""``publisher segment --auto``: run a proposal method on the project's full surface and write it as a
labelled PLY, a segment table in TOML to paste into the project, a preview image and a JSON summary."""

from __future__ import annotations

import io
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..config import AutoSegmentationSettings as AutoSegmentation
from ..config import Project
from ..ingest import write_ply
from ..model import Mesh
from ..render import fit_camera, render
from .assign import palette
from .auto import Proposal, components, ransac_planes, region_growing
from .borders import split_at_borders

__all__ = ["propose", "proposal_files", "run_proposal"]


def propose(mesh: Mesh, settings: AutoSegmentation, method: str | None = None) -> Proposal:
    """The proposal of ``method`` (default: the settings' method) for ``mesh``."""
    method = method or settings.method
    if method == "planes":
        return ransac_planes(mesh, max_planes=settings.max_planes, distance=settings.distance,
                             max_angle=settings.max_angle, min_share=settings.min_share,
                             iterations=settings.iterations, seed=settings.seed)
    if method == "regions":
        return region_growing(mesh, max_angle=settings.max_angle / 2, min_share=settings.min_share)
    return components(mesh, min_share=settings.min_share)


def _describe(part) -> str:
    text = f"{100 * part.area_share:.1f} % of the area, {part.faces:,} faces"
    if part.normal is not None:
        n = ", ".join(f"{c:+.2f}" for c in part.normal)
        text = f"plane with normal ({n}), offset {part.offset:.4g}; " + text
    elif part.description:
        text = f"{part.description}; " + text
    return text


def segment_table(proposal: Proposal, project_name: str) -> str:
    """The proposal as TOML to paste into a project file (ids and names to edit)."""
    lines = [f"# Segment proposal by `publisher segment --auto` (method: {proposal.method}) for {project_name}:",
             f"# {len(proposal.parts)} parts. To use it, replace the project's [[inputs]] with the one",
             "# below (labelled.ply carries the proposal as per-face labels), paste the [segmentation]",
             "# and [[segments]] tables, rename the parts, merge them by listing several labels, and build.",
             "", "[[inputs]]", 'path = "labelled.ply"', "", "[segmentation]", 'attribute = "label"', ""]
    colours = palette(len(proposal.parts))
    for part in proposal.parts:
        kind = "rest" if part.description == "everything else" else proposal.method.rstrip("s")
        lines += ["[[segments]]", f'id = "{kind}-{part.label + 1}"', f'name = "{kind.capitalize()} {part.label + 1}"',
                  f"description = {json.dumps(_describe(part))}",
                  'colour = "#{:02x}{:02x}{:02x}"'.format(*colours[part.label]), f"labels = [{part.label}]", ""]
    return "\n".join(lines)


def proposal_files(mesh: Mesh, origin: np.ndarray, proposal: Proposal, project_name: str,
                   up_axis: str) -> dict[str, bytes]:
    labelled = mesh.with_(labels=proposal.labels, uvs=None, texture=None)
    colours = np.array(palette(len(proposal.parts)), np.uint8)
    # one vertex per (vertex, part) so every face shows its own part's colour
    split = split_at_borders(labelled)
    vertex_label = np.zeros(split.n_vertices, np.int64)
    vertex_label[split.faces.ravel()] = np.repeat(split.labels, 3)
    preview_mesh = split.with_(colors=np.concatenate(
        [colours[vertex_label], np.full((split.n_vertices, 1), 255, np.uint8)], axis=1))
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(render(preview_mesh, fit_camera(mesh, up_axis=up_axis), size=(900, 700))).save(buffer, "PNG")
    summary = {"method": proposal.method, "parts": [asdict(p) for p in proposal.parts]}
    return {"labelled.ply": write_ply(labelled, origin=origin), "segments.toml": segment_table(
        proposal, project_name).encode(), "preview.png": buffer.getvalue(),
            "proposal.json": (json.dumps(summary, indent=2) + "\n").encode()}


def run_proposal(project: Project, project_path: Path, display, method: str | None = None):
    """The build's first stages (ingest, reconstruct: :func:`publisher.pipeline.prepare_surface`), then
    propose segments; return (files, proposal)."""
    from ..pipeline import prepare_surface

    surface = prepare_surface(project, project_path, display)
    with display.stage("propose"):
        proposal = propose(surface.full, project.segmentation.auto, method)
    files = proposal_files(surface.full, surface.scan.origin, proposal, project_path.name, surface.project.up_axis)
    return files, proposal
