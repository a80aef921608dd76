"""``records/paradata.json``: how the model was made and what it rests on (the London Charter's
principle 4: documentation of the methods, and of what is evidence and what hypothesis).

    {
      "paradata_version": 1,
      "object": {"identifier": ..., "title": ...},
      "acquisition": {"method": ..., "instrument": ..., ...},          # object.acquisition as given
      "inputs": ["column.ply"],                                        # checksums: manifest.json
      "processing": [{"step": "ingest", "software": {...}, "settings": {...}, "result": {...}}, ...],
      "deviation": {"units": "m", "diagonal": ..., "levels": [{"name": "d50", "mean": ..., ...}]},
      "evidence": [{"segment": "shaft", "kind": "surveyed", "basis": ..., "sources": [...],
                    "decided_by": ..., "date": ..., "area_share": 0.71}, ...],
      "decisions": [{"what": ..., "who": ..., "date": ...}, ...]
    }

The steps are the stages in the order they ran (ingest, reconstruct for point clouds, segment, annotate,
lods, texture when a level is textured, deviation), each with the software that did it, the settings in
effect and what it found. Every figure is one the stages decided (the Publication's); nothing is
measured again.
"""

from __future__ import annotations

import json
from dataclasses import asdict

import numpy as np

from ..publication import Publication

__all__ = ["PARADATA_VERSION", "paradata", "paradata_json"]

PARADATA_VERSION = 1


def _software(publication: Publication, *names: str) -> dict[str, str]:
    return {name: publication.software[name] for name in ("heritage-publisher", *names)
            if name in publication.software}


def _inputs(publication: Publication) -> list[str]:
    project = publication.project
    if project.segments and project.segments[0].input is not None:
        return [seg.input.as_posix() for seg in project.segments]
    return [item.path.as_posix() for item in project.inputs]


def _area_shares(publication: Publication) -> dict[int, float]:
    """Segment code -> its share of the full level's surface area."""
    mesh = publication.lods[0].mesh
    if not mesh.n_faces:
        return {}
    areas = np.bincount(mesh.labels, weights=mesh.face_areas())
    total = float(areas.sum()) or 1.0
    return {code: round(float(a) / total, 6) for code, a in enumerate(areas) if a > 0}


def _steps(publication: Publication) -> list[dict]:
    project = publication.project
    full = publication.lods[0]
    steps = [{"step": "ingest", "software": _software(publication, "numpy"),
              "settings": {"units": project.units, "up_axis": project.up_axis, "inputs": _inputs(publication)},
              "result": {"origin": [float(v) for v in publication.origin]}}]
    if publication.reconstruction is not None:
        steps.append({"step": "reconstruct", "software": _software(publication, "pymeshlab", "scipy"),
                      # threads left out: the result does not depend on them (manifest.json records them)
                      "settings": project.reconstruct.model_dump(mode="json", exclude={"threads"}),
                      "result": asdict(publication.reconstruction)})
    segments = {spec.id: spec for spec in project.segments}
    steps.append({"step": "segment", "software": _software(publication),
                  "settings": {**project.segmentation.model_dump(mode="json"),
                               "segments": [{"id": s.id, "selector": segments[s.id].selector if s.id in segments
                                             else "rest"} for s in publication.segments]},
                  "result": {"faces": {s.id: int(np.count_nonzero(full.mesh.labels == s.code))
                                       for s in publication.segments}}})
    if publication.annotations:
        steps.append({"step": "annotate", "software": _software(publication),
                      "settings": {"annotations": len(publication.annotations)},
                      "result": {"moved_onto_surface": {n.id: float(n.snapped) for n in publication.annotations}}})
    steps.append({"step": "lods", "software": _software(publication, "pymeshlab"),
                  "settings": project.lods.model_dump(mode="json"),
                  "result": {"levels": [{"name": lod.name, "method": lod.method, "faces": lod.mesh.n_faces,
                                         "vertices": lod.mesh.n_vertices,
                                         "parameters": json.loads(json.dumps(dict(lod.parameters), default=str))}
                                        for lod in publication.lods]}})
    textured = [lod for lod in publication.lods if lod.mesh.texture is not None]
    if textured:
        steps.append({"step": "texture", "software": _software(publication, "xatlas"),
                      "settings": project.texture.model_dump(mode="json"),
                      "result": {"levels": {lod.name: list(lod.mesh.texture.size) for lod in textured}}})
    steps.append({"step": "deviation", "software": _software(publication, "pymeshlab", "scipy"),
                  "settings": {"measured": "from area-uniform samples of each level to the full level's surface"},
                  "result": {"levels": [row.name for row in publication.deviation]}})
    return steps


UNNAMED = "not named (set paradata.author)"
TOOL = "heritage-publisher"


def _author(publication: Publication) -> str:
    """Who chose the settings: ``paradata.author``, else the object's creators."""
    project = publication.project
    return project.paradata.author or "; ".join(project.object.creators) or UNNAMED


def _evidence(publication: Publication) -> list[dict]:
    project = publication.project
    settings = project.paradata
    author = _author(publication)
    specs = {spec.id: spec for spec in project.segments}
    shares = _area_shares(publication)
    out = []
    for segment in publication.segments:
        spec = specs.get(segment.id)
        evidence = spec.evidence if spec is not None else None
        entry = {"segment": segment.id, "name": segment.name,
                 "kind": evidence.kind if evidence else settings.default_evidence,
                 "basis": evidence.basis if evidence else "",
                 "sources": [{"label": k.label, "url": k.url} for k in evidence.sources] if evidence else [],
                 "decided_by": ((evidence.decided_by or author) if evidence
                                else f"{TOOL} (paradata.default_evidence)"),
                 "date": evidence.date if evidence else "",
                 "given": evidence is not None,
                 "area_share": shares.get(segment.code, 0.0)}
        out.append(entry)
    return out


def _decisions(publication: Publication, evidence: list[dict]) -> list[dict]:
    """Who decided what: the settings, the survey, an automatic depth, each segment's ``evidence`` entry,
    each annotation, the budget's and the licence's choices."""
    project = publication.project
    author, tool = _author(publication), TOOL
    out = [{"what": "the settings of this build (the project file)", "who": author}]
    if project.object.acquisition.operator:
        out.append({"what": "the survey", "who": project.object.acquisition.operator,
                    "date": project.object.acquisition.date})
    if publication.reconstruction is not None and project.reconstruct.depth == "auto":
        out.append({"what": f"Poisson depth {publication.reconstruction.depth}", "who": f"{tool} (depth = \"auto\")"})
    for entry in evidence:
        out.append({"what": f"segment {entry['segment']} is {entry['kind']}",
                    "who": entry["decided_by"],
                    "date": entry["date"]})
    for note in publication.annotations:
        out.append({"what": f"annotation {note.number} ({note.id}): {note.title}", "who": note.author or author,
                    "date": note.date})
    if project.budget.email is not None:
        out.append({"what": "the page's levels and texture size", "who": f"{tool} (budget.email)"})
    files = publication.level_files
    if files is not None and files.withheld is not None:
        out.append({"what": f"lods/ withheld: {files.withheld.reason}", "who": f"{tool} (outputs.redistribution)"})
    return [{key: value for key, value in d.items() if value != ""} for d in out]


def paradata(publication: Publication) -> dict:
    """The paradata document of ``publication`` as JSON values."""
    project = publication.project
    rows = [{k: v for k, v in asdict(row).items()} for row in publication.deviation]
    evidence = _evidence(publication)  # once: it measures the full level's face areas
    return {
        "paradata_version": PARADATA_VERSION,
        "object": {"identifier": project.object.identifier, "title": project.object.title},
        "acquisition": project.object.acquisition.model_dump(mode="json"),
        "inputs": _inputs(publication),
        "processing": _steps(publication),
        "deviation": {"units": project.units, "diagonal": publication.lods[0].mesh.diagonal(), "levels": rows},
        "evidence": evidence,
        "decisions": _decisions(publication, evidence),
    }


def paradata_json(doc: dict) -> bytes:
    """Canonical JSON (sorted keys, two-space indent, UTF-8, a final newline)."""
    return (json.dumps(doc, indent=2, sort_keys=True, ensure_ascii=False) + "\n").encode("utf-8")
