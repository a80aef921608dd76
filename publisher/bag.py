"""``--bag``: the deliverable as a BagIt bag (RFC 8493), made in memory.

    built = build(files, project.object, build_time())     # Built: data/<path> and the tag files

Each file becomes ``data/<path>``; the tag files are written as the ``bagit`` library (which
``publisher verify`` uses to validate bags) writes them: ``bagit.txt``, ``bag-info.txt`` (sorted
``Label: value`` lines, with ``Bag-Software-Agent`` and ``Payload-Oxum``), ``manifest-sha256.txt`` (the
payload in directory-walk order: a folder's files, sorted, before its sub-folders) and
``tagmanifest-sha256.txt``. ``bag-info.txt`` carries the object's identifier, title, institution,
licence and rights statement; ``Bagging-Date`` comes from ``SOURCE_DATE_EPOCH`` when set, so bags are
reproducible too.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Mapping
from dataclasses import dataclass

from .builders.built import Built
from .config import ObjectMetadata
from .software import versions

__all__ = ["NAME", "MAKES", "BagFacts", "bag_info", "bag_files", "build", "software"]

NAME = "bag"
MAKES = ("data/<every file>", "bagit.txt", "bag-info.txt", "manifest-sha256.txt", "tagmanifest-sha256.txt")
BAGIT_TXT = b"BagIt-Version: 0.97\nTag-File-Character-Encoding: UTF-8\n"
"""What the bagit library writes as bagit.txt (RFC 8493 section 2.1.1)."""
BAGIT_URL = "https://github.com/LibraryOfCongress/bagit-python"


@dataclass(frozen=True)
class BagFacts:
    """payload_oxum : "<bytes>.<files>" of the payload (RFC 8493 section 2.2.2)."""

    payload_oxum: str


def software() -> dict[str, str]:
    """The bag's software: the bagit library whose layout it writes (and whose agent it names)."""
    return versions(("bagit",))


def bag_info(obj: ObjectMetadata, built: int) -> dict[str, str]:
    """bag-info.txt fields: the reserved ones of RFC 8493 section 2.2.2, then Title, License, Rights."""
    from .licences import licence_url

    rights = obj.licence if not obj.attribution else f"{obj.licence}. {obj.attribution}"
    info = {
        "External-Identifier": obj.identifier,
        "External-Description": obj.title if not obj.description else f"{obj.title}. {obj.description}",
        "Bagging-Date": time.strftime("%Y-%m-%d", time.gmtime(built)),
        "Title": obj.title,
        "License": obj.licence,
        "License-URL": licence_url(obj.licence),
        "Rights-Statement": rights,
    }
    if obj.institution:
        info["Source-Organization"] = obj.institution
    if obj.creators:
        info["Contact-Name"] = "; ".join(obj.creators)
    if obj.date:
        info["Date"] = obj.date
    # bag-info values are single lines (RFC 8493 section 2.2.2: continuation lines would need indenting)
    return {key: " ".join(value.split()) for key, value in info.items()}


def _walk_order(name: str) -> tuple:
    """Sort key of a payload path in os.walk order with sorted names: a folder's files, then its
    sub-folders (as the bagit library lists the payload)."""
    *folders, file = name.split("/")
    return (*((1, folder) for folder in folders), (0, file))


def _manifest_name(name: str) -> str:
    """A path as a manifest line writes it (RFC 8493 section 2.1.3: CR and LF percent-encoded)."""
    return name.replace("\r", "%0D").replace("\n", "%0A")


def _tag_file(fields: Mapping[str, str]) -> bytes:
    return "".join(f"{key}: {fields[key]}\n" for key in sorted(fields)).encode("utf-8")


def bag_files(files: Mapping[str, bytes], obj: ObjectMetadata, built: int) -> dict[str, bytes]:
    """``files`` as a bag: ``data/<path>`` for each, plus bagit.txt, bag-info.txt, manifest-sha256.txt
    and tagmanifest-sha256.txt."""
    names = sorted(files, key=_walk_order)
    manifest = "".join(f"{hashlib.sha256(files[n]).hexdigest()}  {_manifest_name('data/' + n)}\n" for n in names)
    agent = f"bagit.py v{software().get('bagit', 'unknown')} <{BAGIT_URL}>"
    info = {**bag_info(obj, built), "Bag-Software-Agent": agent,
            "Payload-Oxum": f"{sum(len(data) for data in files.values())}.{len(files)}"}
    # tagmanifest order is free (RFC 8493 section 2.2.1); bagit takes os.listdir's, which on the file
    # system the reference bags were made on is this one: fixed here, so every machine writes the same
    tags = {"manifest-sha256.txt": manifest.encode("utf-8"), "bag-info.txt": _tag_file(info), "bagit.txt": BAGIT_TXT}
    tagmanifest = "".join(f"{hashlib.sha256(data).hexdigest()} {name}\n" for name, data in tags.items())
    return {**{f"data/{n}": files[n] for n in names}, **tags, "tagmanifest-sha256.txt": tagmanifest.encode("utf-8")}


def build(files: Mapping[str, bytes], obj: ObjectMetadata, built: int) -> Built[BagFacts]:
    """The bag builder: every file of the deliverable under data/, and the tag files."""
    bagged = bag_files(files, obj, built)
    oxum = f"{sum(len(data) for data in files.values())}.{len(files)}"
    return Built(NAME, bagged, BagFacts(oxum), software())
