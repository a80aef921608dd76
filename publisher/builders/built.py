"""What a builder returns: its files and the facts it decided, so later builders read them.

Every output of a build comes from a builder (a module under ``publisher.builders``, or
``publisher.manifest`` and ``publisher.bag``) that declares its ``NAME`` and the files it ``MAKES`` and
returns a :class:`Built`. The sizes table, the manifest and the PDF's provenance page read the facts of
the builders before them; none re-derives what another decided (MkDocs' build: gather, then write).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Generic, TypeVar

__all__ = ["Built"]

F = TypeVar("F")


@dataclass(frozen=True)
class Built(Generic[F]):
    """name : the builder's NAME; files : {relative path: bytes} it made; facts : its frozen facts
    (a dataclass per builder: the level(s) it carries, what ran, sizes); software : name -> version
    of the libraries and programs that shaped these files."""

    name: str
    files: Mapping[str, bytes]
    facts: F
    software: Mapping[str, str] = field(default_factory=dict)
