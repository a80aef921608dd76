"""The bag's tag files, written in memory, are what the bagit library writes for the same payload."""

from __future__ import annotations

from pathlib import Path

import bagit

from publisher.bag import bag_files, bag_info
from publisher.config import ObjectMetadata

OBJECT = ObjectMetadata(title="Test column ü", identifier="test-column", licence="CC-BY-4.0",
                        attribution="Museo di prova", institution="Museo", creators=["Ada Rossi", "Jean Dupont"],
                        date="2025", description="A column.\nTwo lines.")
FILES = {"manifest.json": b"{}\n", "test-column.pdf": b"%PDF-" * 1000, "html/index.html": b"<!doctype html>",
         "html/viewer.js": b"", "lods/full.ply": b"ply\n", "lods/a/deep.txt": b"x", "report/sizes.md": "ü".encode(),
         "A.txt": b"upper case sorts first", "lods.txt": b"a file named like a folder", "line\nbreak.txt": b"lf"}


def _bagit_library(tmp_path: Path) -> dict[str, bytes]:
    root = tmp_path / "bag"
    for name, data in FILES.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_bytes(data)
    bagit.make_bag(str(root), bag_info(OBJECT, 1700000000), processes=1, checksums=["sha256"])
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def test_the_tag_files_are_the_bagit_librarys(tmp_path):
    ours, theirs = bag_files(FILES, OBJECT, 1700000000), _bagit_library(tmp_path)
    assert sorted(ours) == sorted(theirs)
    for name in ours:
        if name == "tagmanifest-sha256.txt":  # bagit lists the tag files in os.listdir order
            assert sorted(ours[name].splitlines()) == sorted(theirs[name].splitlines())
        else:
            assert ours[name] == theirs[name], name


def test_the_bag_validates_with_the_bagit_library(tmp_path):
    for name, data in bag_files(FILES, OBJECT, 1700000000).items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes(data)
    bag = bagit.Bag(str(tmp_path))
    bag.validate()
    assert bag.info["Payload-Oxum"] == f"{sum(map(len, FILES.values()))}.{len(FILES)}"
    assert bag.info["Bagging-Date"] == "2023-11-14"
