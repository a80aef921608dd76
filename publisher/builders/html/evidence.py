"""Each segment's evidence in the page (the London Charter's principle 4): the "colour by evidence"
mode's colours and patterns (the viewer's config), its legend and each part's evidence in the Info panel
(the template's; Jinja escapes every string). The entries are ``records/paradata.json``'s own
(:func:`publisher.records.paradata.paradata`), so the page and the record say the same.

The four colours are Okabe and Ito's (colour-blind safe: they stay apart under protanopia, deuteranopia
and tritanopia), each at least 4:1 against the page's background; each kind also has its own pattern
drawn on the surface and in the legend's swatch, and its word in the legend, so colour is never the
only sign.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...model import Link
from ...publication import Publication
from ...records.paradata import paradata

__all__ = ["EvidenceKind", "KINDS", "evidence_entries", "evidence_config", "evidence_panel"]


@dataclass(frozen=True)
class EvidenceKind:
    """How the page shows one kind: ``word`` and ``meaning`` (the legend's text), ``colour`` (r, g, b)
    0-255, ``pattern`` (the viewer's and the style sheet's: "solid", "dots", "lines" or "hatch")."""

    word: str
    meaning: str
    colour: tuple[int, int, int]
    pattern: str


KINDS = {  # in the order of certainty, as config.EvidenceSpec.kind defines them
    "surveyed": EvidenceKind("Surveyed", "measured as it stands", (86, 180, 233), "solid"),       # sky blue
    "restored": EvidenceKind("Restored", "measured, but restored in the past", (204, 121, 167), "dots"),  # purple
    "reconstructed": EvidenceKind("Reconstructed", "modelled from evidence where the object is lost",
                                  (240, 228, 66), "lines"),                                        # yellow
    "hypothesis": EvidenceKind("Hypothesis", "modelled from conjecture", (213, 94, 0), "hatch"),  # vermillion
}
PATTERNS = ("solid", "dots", "lines", "hatch")
"""The viewer's pattern numbers (templates/html/src/evidence.js): the index in this tuple."""


def evidence_entries(publication: Publication) -> list[dict] | None:
    """paradata.json's evidence entries (one per segment: kind, basis, sources, decided_by, date, given,
    area_share), or None when ``[paradata]`` is off (no record, no mode). Each call measures the full
    level's face areas: the builder asks once for both pages."""
    if not publication.project.paradata.enabled:
        return None
    return paradata(publication)["evidence"]


def evidence_config(entries: list[dict] | None) -> dict | None:
    """The viewer's part of :func:`evidence_entries`: ``kinds`` {kind: {colour (3,) 0-255, pattern (an
    index of PATTERNS)}} of the kinds present and ``segments`` {segment id: kind}; None: no mode."""
    if entries is None:
        return None
    present = [kind for kind in KINDS if any(e["kind"] == kind for e in entries)]
    return {"kinds": {kind: {"colour": list(KINDS[kind].colour), "pattern": PATTERNS.index(KINDS[kind].pattern)}
                      for kind in present},
            "segments": {e["segment"]: e["kind"] for e in entries}}


def _css(colour: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*colour)


def _percent(share: float) -> str:
    return "under 1 %" if 0 < share < 0.005 else f"{share:.0%}".replace("%", " %")


def evidence_panel(entries: list[dict] | None, ascii_url) -> dict | None:
    """The template's part of :func:`evidence_entries`: ``legend`` (each kind present, in KINDS' order:
    word, meaning, css colour, pattern, the names of its parts and their share of the surface as text)
    and ``segments`` {segment id: kind, word, css colour, pattern, basis, sources [{label, href}],
    decided_by, date, given};
    ``ascii_url`` makes each source's address ASCII (see page.ascii_url). None: no mode."""
    if entries is None:
        return None
    legend = []
    for kind, shown in KINDS.items():
        parts = [e for e in entries if e["kind"] == kind]
        if parts:
            legend.append({"kind": kind, "word": shown.word, "meaning": shown.meaning,
                           "css_colour": _css(shown.colour), "pattern": shown.pattern,
                           "parts": [e["name"] for e in parts],
                           "share": _percent(sum(e["area_share"] for e in parts))})
    segments = {}
    for e in entries:
        shown = KINDS[e["kind"]]
        sources = [Link(s["label"], s["url"]) for s in e["sources"]]  # Link refuses any other scheme
        segments[e["segment"]] = {
            "kind": e["kind"], "word": shown.word, "meaning": shown.meaning, "css_colour": _css(shown.colour),
            "pattern": shown.pattern, "basis": e["basis"], "decided_by": e["decided_by"], "date": e["date"],
            "given": e["given"], "sources": [{"label": s.label, "href": ascii_url(s.href)} for s in sources]}
    return {"legend": legend, "segments": segments}
