"""The object's facts as every deliverable lists them: ordered (label, value) pairs of the object record and
of its acquisition, with the labels decided once (the HTML page's About panel; the PDF's title page and
its "Acquisition" table on the provenance page).

The labels are those of a catalogue record: the object group names the record (Identifier, Institution,
Creators, Date, Licence, Attribution); the acquisition group, shown under its own "Acquisition" heading,
says how the survey was made (Method, Instrument, Software, Date, Operator, Notes). Facts without a value
are left out.
"""

from __future__ import annotations

from dataclasses import dataclass

from .config import ObjectMetadata

__all__ = ["ObjectFacts", "object_facts", "LICENCE", "ACQUISITION"]

LICENCE = "Licence"
"""The label of the licence fact (a deliverable may make its value a link)."""
ACQUISITION = "Acquisition"
"""The heading of the acquisition group on the HTML page (the PDF's provenance page has the same)."""


@dataclass(frozen=True)
class ObjectFacts:
    """``object`` and ``acquisition``: tuples of (label, value) strings, in display order."""

    object: tuple[tuple[str, str], ...]
    acquisition: tuple[tuple[str, str], ...]


def _given(facts: tuple[tuple[str, str], ...]) -> tuple[tuple[str, str], ...]:
    return tuple((label, value) for label, value in facts if value)


def object_facts(obj: ObjectMetadata) -> ObjectFacts:
    """The facts of ``obj`` and of its acquisition; several creators are joined with "; " (a name may hold
    a comma: "Smith, J.")."""
    a = obj.acquisition
    return ObjectFacts(
        object=_given((("Identifier", obj.identifier), ("Institution", obj.institution),
                       ("Creators", "; ".join(obj.creators)), ("Date", obj.date), (LICENCE, obj.licence),
                       ("Attribution", obj.attribution))),
        acquisition=_given((("Method", a.method), ("Instrument", a.instrument), ("Software", a.software),
                            ("Date", a.date), ("Operator", a.operator), ("Notes", a.notes))))
