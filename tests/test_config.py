"""The project schema as a contract: docstrings, sizes, command-line overrides, licences."""

from __future__ import annotations

import re
import warnings

import pytest
from pydantic import BaseModel

from publisher.config import BudgetSettings, Project, project_from_dict
from publisher.errors import ConfigError, PublisherWarning
from publisher.licences import RIGHTS_STATEMENTS, normalise_licence, requires_attribution

MINIMAL = {"object": {"title": "x", "identifier": "x", "licence": "CC0-1.0"},
           "inputs": [{"path": "scan.ply"}]}


def _project(tmp_path, **sections) -> Project:
    return project_from_dict({**MINIMAL, **sections}, source=tmp_path / "publisher.toml")


def _models(model: type[BaseModel], seen: set) -> None:
    """Every model reachable from ``model`` through its fields (sections, list items, rules)."""
    if model in seen:
        return
    seen.add(model)
    for info in model.model_fields.values():
        for candidate in re.findall(r"[A-Za-z]+", str(info.annotation)):
            found = getattr(__import__("publisher.config", fromlist=[candidate]), candidate, None)
            if isinstance(found, type) and issubclass(found, BaseModel):
                _models(found, seen)


def _all_fields():
    seen: set = set()
    _models(Project, seen)
    return [(model.__name__, name, info) for model in sorted(seen, key=lambda m: m.__name__)
            for name, info in model.model_fields.items()]


MEASUREMENT = re.compile(r"\b\d[\d.,]*\s?ms\b|busy|\d-core|Chromium|this machine|this VM", re.IGNORECASE)


@pytest.mark.parametrize("model, name, info", _all_fields(), ids=lambda v: v if isinstance(v, str) else "")
def test_every_option_says_what_its_default_and_no_measurements(model, name, info):
    text = info.description or ""
    assert text, f"{model}.{name} has no docstring"
    assert len(text.strip().splitlines()) <= 3, f"{model}.{name}: more than three lines"
    assert not MEASUREMENT.search(text), f"{model}.{name}: measurements belong in benchmarks/RESULTS.md"
    is_section = isinstance(info.default, BaseModel) or "Settings" in str(info.annotation) \
        or "Metadata" in str(info.annotation)
    has_default = not info.is_required()
    exempt = (("Project", "up_axis"), ("Project", "base_dir"))  # up_axis: the orientation work rewrites it
    if has_default and not is_section and (model, name) not in exempt:
        assert "default" in text.lower(), f"{model}.{name}: the docstring does not give the default"


def test_section_models_are_named_settings_or_metadata():
    for name, info in Project.model_fields.items():
        default = info.default
        if isinstance(default, BaseModel):
            assert type(default).__name__.endswith("Settings"), name
    assert Project.model_fields["object"].annotation.__name__ == "ObjectMetadata"


@pytest.mark.parametrize("text, size", [("10MB", 10_000_000), ("9.5 MB", 9_500_000), ("800kB", 800_000),
                                        ("25MiB", 25 * 2**20), ("10MiB", 10 * 2**20), ("2 GiB", 2 * 2**30),
                                        ("1000000", 1_000_000), (1_000_000, 1_000_000)])
def test_budget_sizes_powers_of_1000_and_1024(text, size):
    assert BudgetSettings(email=text).email == size


@pytest.mark.parametrize("text, message", [("ten", "not a size: 'ten'"), ("10 XB", "not a size"),
                                           ("-5", "not a size"), ("0", "must be a positive size"),
                                           (0, "must be a positive size"), (True, "not a size"),
                                           (9.5, "not a size")])
def test_bad_budget_sizes(tmp_path, text, message):
    with pytest.raises(ConfigError, match=re.escape(message)) as caught:
        _project(tmp_path, budget={"email": text})
    assert str(caught.value).startswith(f"{tmp_path / 'publisher.toml'}: budget.email: ")


def test_with_overrides_changes_only_what_is_given(tmp_path):
    project = _project(tmp_path, reconstruct={"threads": 3}, pdf={"engine": "latex"})
    assert project.with_overrides() == project
    changed = project.with_overrides(threads=1, pdf_engine="native", budget="9.5 MB", bag=True)
    assert (changed.reconstruct.threads, changed.pdf.engine, changed.budget.email, changed.outputs.bag) == \
        (1, "native", 9_500_000, True)
    assert changed.reconstruct.depth == project.reconstruct.depth and changed.object == project.object
    assert project.reconstruct.threads == 3  # the original is untouched (frozen)


@pytest.mark.parametrize("kwargs, where, message", [
    ({"threads": 0}, "--threads", "greater than or equal to 1"),
    ({"pdf_engine": "word"}, "--pdf-engine", "'auto', 'latex' or 'native'"),
    ({"budget": "lots"}, "--budget", "not a size: 'lots'"),
])
def test_with_overrides_names_the_flag(tmp_path, kwargs, where, message):
    with pytest.raises(ConfigError, match=re.escape(message)) as caught:
        _project(tmp_path).with_overrides(**kwargs)
    assert caught.value.where == where


def test_with_overrides_runs_the_checks_across_sections(tmp_path):
    project = _project(tmp_path, html={"enabled": False})
    with pytest.raises(ConfigError, match="budget.email: the budget is for the HTML e-mail zip") as caught:
        project.with_overrides(budget="10MB", bag=True)
    assert caught.value.where == "--budget --bag"


@pytest.mark.parametrize("given, canonical", [
    ("cc-by-4.0", "CC-BY-4.0"), ("CC0-1.0", "CC0-1.0"), ("MIT OR Apache-2.0", "MIT OR Apache-2.0"),
    ("GPL-2.0+", "GPL-2.0-or-later"), ("Apache-2.0 WITH LLVM-exception", "Apache-2.0 WITH LLVM-exception"),
    ("LicenseRef-museum-terms", "LicenseRef-museum-terms"), ("NOASSERTION", "NOASSERTION"),
    *[(uri, uri) for uri in ("https://creativecommons.org/publicdomain/mark/1.0/",
                             "http://creativecommons.org/publicdomain/mark/1.0/")],
    ("http://rightsstatements.org/vocab/NoC-US/1.0/", "http://rightsstatements.org/vocab/NoC-US/1.0/"),
])
def test_licences_accepted_in_their_canonical_spelling(given, canonical):
    assert normalise_licence(given) == canonical


@pytest.mark.parametrize("statement", RIGHTS_STATEMENTS)
def test_every_rights_statement_is_accepted(statement):
    for scheme in ("http", "https"):
        uri = f"{scheme}://rightsstatements.org/vocab/{statement}/1.0/"
        assert normalise_licence(uri) == uri
    with pytest.raises(ValueError):
        normalise_licence(f"https://rightsstatements.org/vocab/{statement}/2.0/")


@pytest.mark.parametrize("licence, needs", [
    ("CC-BY-4.0", True), ("CC-BY-NC-ND-3.0-IGO", True), ("ODbL-1.0", True), ("MIT AND CC-BY-SA-4.0", True),
    ("CC-BY-4.0 OR CC0-1.0", False), ("CC0-1.0", False), ("MIT", False),
    ("https://rightsstatements.org/vocab/InC/1.0/", False), ("LicenseRef-x", False),
])
def test_which_licences_require_attribution(licence, needs):
    assert requires_attribution(normalise_licence(licence)) is needs


def test_attribution_warning_is_one_line_naming_file_and_field(tmp_path):
    data = {**MINIMAL, "object": {**MINIMAL["object"], "licence": "CC-BY-4.0"}}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        project_from_dict(data, source=tmp_path / "publisher.toml")
    messages = [str(w.message) for w in caught if issubclass(w.category, PublisherWarning)]
    assert len(messages) == 1 and "\n" not in messages[0]
    assert messages[0].startswith(f"{tmp_path / 'publisher.toml'}: object.attribution: "
                                  "CC-BY-4.0 requires attribution")
