"""The licence as a link and as the lines every picture of the model carries."""

from __future__ import annotations

from ...config import ObjectMetadata
from ...licences import licence_url
from ...publication import Publication

__all__ = ["licence_url", "rights_lines", "withheld_note"]  # licence_url: publisher.licences's


def rights_lines(obj: ObjectMetadata) -> list[str]:
    """The credit stamped on screenshots: title and identifier, then licence, attribution, institution."""
    credit = " · ".join(part for part in (f"Licence: {obj.licence}", obj.attribution, obj.institution) if part)
    return [f"{obj.title} ({obj.identifier})", credit]


def withheld_note(publication: Publication) -> str:
    """The footer's sentence when the levels builder withheld the level meshes (naming them and why),
    else "" (the page says nothing of files it does not carry)."""
    facts = publication.level_files
    if facts is None or facts.withheld is None:
        return ""
    names = ", ".join(lod.name for lod in publication.lods)
    return f"Level meshes withheld from this deliverable ({names}): {facts.withheld.reason}"
