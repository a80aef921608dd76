"""The e-mail size budget: which level and texture size the HTML page carries so ``<id>-email.zip`` fits.

Candidates are tried largest first: levels by face count (the page also carries up to
``html.max_levels - 1`` smaller levels for LoD switching), and for each level texture sizes from
``html.texture_size`` halving down to 256 px. A level whose zip does not fit even with the smallest
texture is skipped at once. The first candidate that fits wins; every size measured is the real zip,
built by the HTML builder, and the chosen one is returned built (the pipeline does not build it again).
When nothing fits, the smallest candidate is kept and a warning says so.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

from .builders.built import Built
from .errors import PublisherWarning
from .publication import Publication

__all__ = ["BudgetChoice", "fit_budget", "MIN_TEXTURE"]

MIN_TEXTURE = 256
"""The smallest page texture the budget goes down to (pixels)."""


@dataclass(frozen=True)
class BudgetChoice:
    """What the budget chose: ``levels`` the page carries (largest first), ``texture_size``, ``size``
    the zip's bytes, ``fits``; ``tried`` every (level, texture size, zip bytes) measured, in order;
    ``reason`` one sentence for people."""

    limit: int
    file: str
    levels: list[str]
    texture_size: int
    size: int
    fits: bool
    reason: str
    tried: list[tuple[str, int, int]] = field(default_factory=list)


def _mb(n: int) -> str:
    from .builders.reports import human_size

    return human_size(n)


def _texture_sizes(lods, largest: int) -> list[int]:
    """Page texture sizes worth trying for ``lods``: from the largest baked texture (capped at
    ``largest``) halving down to MIN_TEXTURE; [largest] when no level is textured."""
    edges = [max(lod.mesh.texture.size) for lod in lods if lod.mesh.texture is not None]
    if not edges:
        return [largest]
    size = largest
    while size // 2 >= max(edges):  # downscaling to more than the texture has changes nothing
        size //= 2
    sizes = [size]
    while sizes[-1] // 2 >= MIN_TEXTURE:
        sizes.append(sizes[-1] // 2)
    return sizes


def fit_budget(publication: Publication, limit: int) -> tuple[Publication, BudgetChoice, Built]:
    """The publication with ``html.lods`` and ``html.texture_size`` set so the e-mail zip is at most
    ``limit`` bytes, what was chosen and why, and the HTML builder's result for it."""
    from .builders import html as html_builder
    from .builders.html.models import choose_lods

    project = publication.project
    settings = project.html
    name = f"{publication.identifier}-email.zip"
    carried_by_level = {}
    for lod in choose_lods(publication.lods, settings.model_copy(update={"max_levels": 8})):
        auto = settings.model_copy(update={"lods": "auto", "max_faces": lod.mesh.n_faces})
        carried_by_level[lod.name] = [x.name for x in choose_lods(publication.lods, auto)]
    tried: list[tuple[str, int, int]] = []
    measured: dict[tuple, tuple[Publication, int]] = {}
    pages: dict[tuple, Built] = {}  # the HTML builder's result of each candidate, by (levels, texture)

    def candidate(levels: list[str], texture: int) -> tuple[Publication, int]:
        key = (tuple(levels), texture)
        if key not in measured:
            html = settings.model_copy(update={"lods": tuple(levels), "texture_size": texture})
            trial = dataclasses.replace(publication, project=project.model_copy(update={"html": html}))
            pages[key] = html_builder.build(trial)
            measured[key] = trial, pages[key].facts.zip
            tried.append((levels[0], texture, measured[key][1]))
        return measured[key]

    skipped = []
    for top, levels in carried_by_level.items():
        lods = [publication.lod(n) for n in levels]
        options = _texture_sizes(lods, settings.texture_size)
        smallest, size = candidate(levels, options[-1])
        if size > limit:
            skipped.append(f"{top} does not fit even with {options[-1]} px textures ({_mb(size)})"
                           if len(options) > 1 else f"{top} does not fit ({_mb(size)})")
            continue
        chosen, chosen_size, texture = smallest, size, options[-1]
        for option in options[:-1]:
            trial, size = candidate(levels, option)
            if size <= limit:
                chosen, chosen_size, texture = trial, size, option
                break
        lod = publication.lod(top)
        also = f"; with {', '.join(levels[1:])} for LoD switching" if len(levels) > 1 else ""
        detail = "vertex colour" if all(x.mesh.texture is None for x in lods) else f"{texture} px textures"
        reason = (f"{top} ({lod.mesh.n_faces:,} faces{also}) with {detail}: {name} is {_mb(chosen_size)} of "
                  f"{_mb(limit)}")
        if texture != options[0]:
            reason += f" ({options[options.index(texture) - 1]} px would be larger than the budget)"
        if skipped:
            reason += "; " + "; ".join(skipped)
        choice = BudgetChoice(limit, name, levels, texture, chosen_size, True, reason, tried)
        return chosen, choice, pages[(tuple(levels), texture)]
    # nothing fits: the smallest candidate, with a warning
    top = list(carried_by_level)[-1]
    texture = _texture_sizes([publication.lod(top)], settings.texture_size)[-1]
    trial, size = candidate([top], texture)
    reason = (f"nothing fits {_mb(limit)}: the smallest level {top} alone with {texture} px textures makes "
              f"{name} {_mb(size)}")
    warnings.warn(f"budget: {reason}", PublisherWarning, stacklevel=2)
    return trial, BudgetChoice(limit, name, [top], texture, size, False, reason, tried), pages[((top,), texture)]
