"""Command-line overrides of the project file."""

from __future__ import annotations

import pikepdf
import pytest

from tests.conftest import cli, write_project


@pytest.mark.slow
def test_pdf_engine_flag_overrides_the_file(tmp_path, small_column_ply):
    extra = ('[texture]\nenabled = false\n[html]\nenabled = false\n[pdf]\nengine = "latex"\n'
             '[[lods.levels]]\nratio = 0.1\n')
    project = write_project(tmp_path, small_column_ply, depth=7, extra=extra)
    result = cli("build", project, "-o", tmp_path / "out", "--pdf-engine", "native")
    assert result.code == 0, result.err
    with pikepdf.open(tmp_path / "out" / "test-column.pdf") as pdf:
        subtypes = {str(a.get("/Subtype")) for page in pdf.pages for a in page.get("/Annots", [])}
    assert "/3D" in subtypes and "/RichMedia" not in subtypes  # the native engine's annotation


def test_unknown_engine_is_refused(tmp_path, small_column_ply):
    result = cli("build", write_project(tmp_path, small_column_ply), "-o", tmp_path / "o", "--pdf-engine", "word")
    assert result.code == 2 and not (tmp_path / "o").exists()
