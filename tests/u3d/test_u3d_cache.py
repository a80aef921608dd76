"""Where the compiled kernels live: one folder per version of the u3d sources (u3d.cache)."""

from __future__ import annotations

import shutil

import numba
import pytest

from u3d import cache, coder, faces, updates


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="NUMBA_DISABLE_JIT: no kernels to cache")
def test_every_kernel_is_cached_in_the_folder_of_these_sources():
    folder = str(cache.cache_dir())
    assert folder.endswith("u3d-" + cache.sources_hash())
    for kernel in (faces.encode_faces, coder.flush, updates.code_updates):
        assert kernel._cache._cache_path == folder
        assert kernel._cache._impl.locator.get_source_stamp() == cache.sources_hash()


def test_an_edit_to_any_source_selects_another_folder(tmp_path):
    copy = tmp_path / "u3d"
    shutil.copytree(cache.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert cache.sources_hash(copy) == cache.sources_hash()
    coder_py = copy / "coder.py"
    coder_py.write_text(coder_py.read_text() + "\n# an edit to an inlined module\n")
    assert cache.sources_hash(copy) != cache.sources_hash()


def test_the_folder_follows_numba_cache_dir(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert cache.cache_dir().parent == tmp_path
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_dir().parent == tmp_path / "xdg" / "heritage-publisher" / "numba"
