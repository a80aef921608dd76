"""``publisher verify OUT``: check a delivered folder against its ``manifest.json``.

Every output the manifest lists must be there with the same size and sha256; a file the manifest does
not list is reported too (something was added after delivery). A BagIt bag is also validated as a bag
(its own checksum manifests, Payload-Oxum) with the ``bagit`` library.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .errors import ExitStatus
from .manifest import MANIFEST, manifest_path, read_manifest, sha256_file

__all__ = ["VerifyResult", "verify_folder"]



def _is_tag_file(name: str) -> bool:
    """A BagIt tag file at the top of a bag (RFC 8493 section 2)."""
    return name in ("bagit.txt", "bag-info.txt") or (
        "/" not in name and name.startswith(("manifest-", "tagmanifest-")) and name.endswith(".txt"))


@dataclass(frozen=True)
class VerifyResult:
    """folder; ok; checked : how many listed files were compared; missing / changed / unexpected :
    relative paths; bag : None, or the bag check's outcome ("valid" or its error)."""

    folder: str
    ok: bool
    checked: int
    missing: list[str] = field(default_factory=list)
    changed: list[str] = field(default_factory=list)
    unexpected: list[str] = field(default_factory=list)
    bag: str | None = None
    identifier: str = ""
    built: str = ""

    @property
    def exit_code(self) -> ExitStatus:
        return ExitStatus.SUCCESS if self.ok else ExitStatus.VERIFY_DIFFERS

    def to_json(self) -> dict:
        return {**asdict(self), "exit_code": self.exit_code}


def _files_under(root: Path) -> set[str]:
    found = set()
    for folder, _, names in os.walk(root):
        for name in names:
            found.add((Path(folder) / name).relative_to(root).as_posix())
    return found


def _check_bag(folder: Path) -> str:
    import bagit

    try:
        bagit.Bag(str(folder)).validate(processes=1)
    except bagit.BagValidationError as exc:
        details = "; ".join(str(d) for d in getattr(exc, "details", [])[:5])
        return f"invalid bag: {exc.message}" + (f" ({details})" if details else "")
    except bagit.BagError as exc:
        return f"invalid bag: {exc}"
    return "valid"


def verify_folder(folder: Path) -> VerifyResult:
    """Compare ``folder`` with its manifest (InputError when it has none)."""
    folder = Path(folder)
    doc = read_manifest(folder)
    payload = manifest_path(folder).parent
    bag = _check_bag(folder) if payload != folder else None
    listed = {}
    for entry in doc["outputs"]:
        listed[entry["path"]] = entry
    prefix = "" if payload == folder else "data/"  # names are reported relative to ``folder``
    missing, changed = [], []
    for name, entry in sorted(listed.items()):
        path = payload / name
        if not path.is_file():
            missing.append(prefix + name)
        elif path.stat().st_size != entry["size"] or sha256_file(path) != entry["sha256"]:
            changed.append(prefix + name)
    unexpected = [prefix + name for name in sorted(_files_under(payload) - set(listed) - {MANIFEST})]
    if prefix:
        unexpected += sorted(name for name in _files_under(folder)
                             if not name.startswith(prefix) and not _is_tag_file(name))
    ok = not (missing or changed or unexpected) and bag in (None, "valid")
    return VerifyResult(str(folder), ok, len(listed), missing, changed, unexpected, bag,
                        doc.get("object", {}).get("identifier", ""), doc.get("built", ""))
