"""``manifest.json``: what a deliverable was made from, how, with what, and what it holds.

    {
      "manifest_version": 1,
      "generator": "heritage-publisher 0.1.0",
      "built": "2023-11-14T22:13:20Z",           # SOURCE_DATE_EPOCH when set, else the build's time
      "source_date_epoch": 1700000000,            # or null
      "object": {"identifier": ..., "title": ..., "licence": ..., "attribution": ..., "institution": ...},
      "project": {"path": "publisher.toml", "sha256": ..., "size": ...},
      "inputs": [{"path": "column.ply", "sha256": ..., "size": ...}, ...],   # relative to the project file
      "parameters": {...},                        # every setting in effect (defaults, overrides, budget)
      "choices": {"budget": {...} | null, "lods_withheld": ..., "records": {"level", "rights", "left_out"},
                  "poisson_sample": {"points": ..., "of": ..., "reason": ...} | null},
      "software": {"heritage-publisher": ..., "python": ..., "pymeshlab": ..., "tex": ..., "three.js": ...},
      "annotations": [{"number": 1, "id": ..., "position": [x, y, z], ...}, ...],   # file coordinates
      "outputs": [{"path": "lods/full.ply", "sha256": ..., "size": ...}, ...]   # every other file, sorted
    }

The text is canonical (sorted keys, two-space indent, a final newline), so two builds from the same
inputs with the same ``SOURCE_DATE_EPOCH`` write the same bytes. ``owner_password`` is never written.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Iterable, Mapping
from pathlib import Path

from . import __version__
from .builders.built import Built
from .config import Project
from .errors import InputError

__all__ = ["NAME", "MAKES", "MANIFEST", "MANIFEST_VERSION", "source_date_epoch", "build_time", "file_entry",
           "input_entries", "parameters", "software_of", "make_manifest", "build", "read_manifest", "sha256_file"]

MANIFEST = "manifest.json"
MANIFEST_VERSION = 1
NAME = "manifest"
MAKES = (MANIFEST,)


def source_date_epoch() -> int | None:
    """``SOURCE_DATE_EPOCH`` as an integer, or None when unset (reproducible-builds.org convention)."""
    value = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if not value:
        return None
    if not value.isdigit():
        from .errors import ConfigError

        raise ConfigError(f"must be a whole number of seconds since 1970, got {value!r}", where="SOURCE_DATE_EPOCH")
    return int(value)


def build_time() -> int:
    """The build's timestamp: ``SOURCE_DATE_EPOCH`` when set, else now."""
    epoch = source_date_epoch()
    return int(time.time()) if epoch is None else epoch


def _iso(seconds: int) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(seconds))


def sha256_file(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def file_entry(path: Path, name: str) -> dict:
    """{"path": name, "sha256": ..., "size": ...} of a file on disk."""
    try:
        return {"path": name, "sha256": sha256_file(path), "size": path.stat().st_size}
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", path=path) from None


def _relative(path: Path, base: Path) -> str:
    path, base = Path(os.path.abspath(path)), Path(os.path.abspath(base))
    try:
        return path.relative_to(base).as_posix()
    except ValueError:
        return Path(os.path.relpath(path, base)).as_posix()


def input_entries(sources, project: Project) -> list[dict]:
    """One entry per input file (scans and their companions: MTL, textures, .bin), paths relative to
    the project file's folder, in reading order without repeats."""
    seen: dict[str, Path] = {}
    for path in sources:
        seen.setdefault(_relative(Path(path), project.base_dir), Path(path))
    return [file_entry(path, name) for name, path in seen.items()]


def parameters(project: Project) -> dict:
    """Every setting in effect, as JSON values (the folder the project lives in and the PDF's owner
    password are left out)."""
    data = project.model_dump(mode="json", exclude={"base_dir"})
    if data.get("pdf", {}).get("owner_password"):
        data["pdf"]["owner_password"] = "(set, not recorded)"
    return data


def _project_entry(project: Project, project_file: Path | None) -> dict | None:
    """The project file's entry: it lives in ``project.base_dir`` (``load_project`` puts it there;
    ``project_file`` may be a label, as the demo's is)."""
    if project_file is None:
        return None
    path = project.base_dir / Path(project_file).name
    if not path.is_file():
        return {"path": Path(project_file).name, "sha256": None, "size": None}
    return file_entry(path, path.name)


def software_of(stages: Mapping[str, str], builts: Iterable[Built]) -> dict[str, str]:
    """The one software list: what the stages ran, then what each builder names (the PDF's engine and
    TeX program, three.js, ...)."""
    out = dict(stages)
    for built in builts:
        out.update(built.software)
    return out


def make_manifest(project: Project, project_file: Path | None, sources, outputs: Mapping[str, bytes],
                  choices: dict | None = None, software: Mapping[str, str] | None = None,
                  annotations: list[dict] | None = None) -> bytes:
    """The manifest of a build of ``project`` from ``sources`` (input paths) writing ``outputs``, made
    with ``software`` (name -> version, see :func:`software_of`); ``annotations`` are the records of
    :func:`publisher.annotation_records.annotation_records` (placed on the surface)."""
    epoch = source_date_epoch()
    obj = project.object
    doc = {
        "manifest_version": MANIFEST_VERSION,
        "generator": f"heritage-publisher {__version__}",
        "built": _iso(build_time()),
        "source_date_epoch": epoch,
        "object": {"identifier": obj.identifier, "title": obj.title, "licence": obj.licence,
                   "attribution": obj.attribution, "institution": obj.institution},
        "project": _project_entry(project, project_file),
        "inputs": input_entries(sources, project),
        "parameters": parameters(project),
        "choices": choices or {},
        "software": dict(software or {}),
        "annotations": list(annotations or []),
        "outputs": [{"path": name, "sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}
                    for name, data in sorted(outputs.items()) if name != MANIFEST],
    }
    return (json.dumps(doc, indent=2, sort_keys=True, ensure_ascii=False) + "\n").encode("utf-8")


def build(project: Project, project_file: Path | None, sources, builts: Iterable[Built],
          stage_software: Mapping[str, str], choices: dict, annotations: list[dict] | None = None) -> Built[None]:
    """The manifest builder: ``manifest.json`` over every file of ``builts``, with their software joined
    and the annotations' records."""
    builts = list(builts)
    outputs = {name: data for built in builts for name, data in built.files.items()}
    software = software_of(stage_software, builts)
    data = make_manifest(project, project_file, sources, outputs, choices, software, annotations)
    return Built(NAME, {MANIFEST: data}, None)


def manifest_path(folder: Path) -> Path:
    """Where a deliverable keeps its manifest: ``manifest.json``, or ``data/manifest.json`` in a bag."""
    folder = Path(folder)
    if (folder / "bagit.txt").is_file():
        return folder / "data" / MANIFEST
    return folder / MANIFEST


def read_manifest(folder: Path) -> dict:
    """The manifest of a deliverable folder (InputError when absent or unreadable)."""
    path = manifest_path(folder)
    if not Path(folder).is_dir():
        raise InputError("not a folder (give a deliverable folder written by publisher build)", path=folder)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("no manifest.json: not a deliverable written by publisher build", path=folder) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"unreadable manifest: {exc}", path=path) from None
    if not isinstance(doc, dict) or not isinstance(doc.get("outputs"), list):
        raise InputError("not a heritage-publisher manifest (no outputs list)", path=path)
    return doc
