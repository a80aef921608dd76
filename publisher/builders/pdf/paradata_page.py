"""The "Processing and evidence" page of both engines, read off the paradata document.

:func:`paradata_page` turns the dict of :func:`publisher.records.paradata.paradata` (the very one written
as ``records/paradata.json``) into plain, unescaped strings and links: the acquisition, every processing
step with its software, settings and result, a short deviation table, each segment's evidence and who
decided what. Nothing is measured or derived here, only formatted, so the page and paradata.json cannot
disagree. Long lists and mappings are summarised (their first entries and how many more), and a value
longer than :data:`MAX_VALUE` characters is cut, naming paradata.json as the place of the whole.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from ...model import Link
from ...report import unit_name
from .document import Fact, Table

__all__ = ["StepRow", "EvidenceRow", "ParadataPage", "paradata_page", "value_text", "LIST_SHOWN", "MAX_VALUE",
           "RECORD"]

LIST_SHOWN = 12
"""A list or mapping of more entries than this shows its first three and how many more (a step's
settings are short mappings, shown whole; a result per annotation or per input file may be long)."""
MAX_VALUE = 1200
"""The longest value shown in full, in characters."""
RECORD = "records/paradata.json"


@dataclass(frozen=True)
class StepRow:
    """A processing step: ``number`` from 1, ``step`` its name ("ingest", ...), ``software`` "name version"
    joined, ``settings`` and ``result`` one Fact per top-level key (label the key, value formatted), in
    paradata.json's order (sorted keys)."""

    number: int
    step: str
    software: str
    settings: tuple[Fact, ...]
    result: tuple[Fact, ...]


@dataclass(frozen=True)
class EvidenceRow:
    """A segment's evidence: ``kind`` one of surveyed / restored / reconstructed / hypothesis (printed as
    the word); ``sources`` the documents that are links, ``unlinked`` the labels of the others; ``share``
    its share of the full level's area ("68.1 %"); ``decided`` "who, date"."""

    segment: str
    name: str
    kind: str
    basis: str
    sources: tuple[Link, ...]
    unlinked: tuple[str, ...]
    share: str
    decided: str


@dataclass(frozen=True)
class ParadataPage:
    acquisition: tuple[Fact, ...]
    steps: tuple[StepRow, ...]
    deviation: Table
    evidence: tuple[EvidenceRow, ...]
    decisions: Table


def _number(value: int | float) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return f"{value:,}"
    return f"{value:.6g}"


def _cut(text: str) -> str:
    if len(text) <= MAX_VALUE:
        return text
    return f"{text[:MAX_VALUE].rstrip()} \u2026 ({len(text) - MAX_VALUE:,} characters more in {RECORD})"


def _summary(items: list[str], separator: str, what: str) -> str:
    if len(items) <= LIST_SHOWN:
        return separator.join(items)
    return (f"{len(items):,} {what}: " + separator.join(items[:3])
            + f"{separator}\u2026 {len(items) - 3:,} more in {RECORD}")


def _scalar(value) -> bool:
    return not isinstance(value, (Mapping, list, tuple)) or not value


def _inline(value) -> str:
    """Scalars as themselves; a mapping "key value, key value" (a nested one in parentheses); a list of
    scalars "a, b, c"; a list of mappings or lists "...; ..."."""
    if value is None:
        return "none"
    if isinstance(value, (bool, int, float)):
        return _number(value)
    if isinstance(value, str):
        return value
    if isinstance(value, Mapping):
        return _summary([f"{key} {_inline(v)}" if _scalar(v) else f"{key} ({_inline(v)})"
                         for key, v in sorted(value.items()) if v is not None], ", ", "entries")
    if not value:
        return "none"
    if all(_scalar(v) for v in value):
        return _summary([_inline(v) for v in value], ", ", "items")
    return _summary([_inline(v) for v in value], "; ", "items")


def value_text(value) -> str:
    """A JSON value as the page prints it: numbers as in paradata.json (integers with thousands
    separators, floats to 6 significant digits), true/false as yes/no, null as "none", lists and
    mappings inline (keys sorted, as paradata.json has them) and summarised beyond :data:`LIST_SHOWN`
    entries, cut beyond :data:`MAX_VALUE`."""
    return _cut(_inline(value))


def _facts(mapping: Mapping) -> tuple[Fact, ...]:
    return tuple(Fact(str(key), value_text(value)) for key, value in sorted(mapping.items()))


def _software(software: Mapping[str, str]) -> str:
    return ", ".join(f"{name} {version}" for name, version in software.items())


def _deviation(deviation: Mapping, deviation_part: str | None) -> Table:
    units = deviation["units"]
    unit = f" ({unit_name(units)})"
    rows = tuple((r["name"], r["method"], f"{r['faces']:,}", f"{r['mean']:.3g}", f"{r['rms']:.3g}", f"{r['max']:.3g}",
                  f"{100 * r['max_rel']:.3g} %") for r in deviation["levels"])
    where = (f"the whole table, with sizes: \u201c{deviation_part}\u201d" if deviation_part
             else f"every figure: {RECORD}")
    note = (f"Distances from each level's surface to the full-resolution mesh, bounding-box diagonal "
            f"{deviation['diagonal']:.3g} {unit_name(units)}; {where}." if rows
            else "No level was measured against the full-resolution mesh (there is only the full level).")
    return Table(("Level", "Method", "Faces", f"Mean{unit}", f"RMS{unit}", f"Max{unit}", "Max / diagonal"), rows,
                 "llrrrrr", note)


def _evidence(entry: Mapping) -> EvidenceRow:
    links, unlinked = [], []
    for source in entry["sources"]:
        try:
            links.append(Link(source["label"], source["url"]))
        except ValueError:  # not http(s), mailto or doi: the label only
            unlinked.append(source["label"])
    decided = ", ".join(x for x in (entry["decided_by"], entry.get("date", "")) if x)
    return EvidenceRow(entry["segment"], entry["name"], entry["kind"], entry["basis"], tuple(links), tuple(unlinked),
                       f"{100 * entry['area_share']:.1f} %", decided)


def paradata_page(doc: Mapping, deviation_part: str | None = None) -> ParadataPage:
    """The page of the paradata document ``doc``; ``deviation_part`` the heading of the report's
    deviation part when it is written (the short table then refers to it)."""
    acquisition = tuple(Fact(key.replace("_", " ").capitalize(), value_text(value))
                        for key, value in doc["acquisition"].items() if value not in ("", None))
    steps = tuple(StepRow(n, s["step"], _software(s["software"]), _facts(s["settings"]), _facts(s["result"]))
                  for n, s in enumerate(doc["processing"], 1))
    decisions = Table(("What", "Who", "When"),
                      tuple((d["what"], d["who"], d.get("date", "")) for d in doc["decisions"]), "lll")
    return ParadataPage(acquisition, steps, _deviation(doc["deviation"], deviation_part),
                        tuple(_evidence(e) for e in doc["evidence"]), decisions)
