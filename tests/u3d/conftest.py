"""Fixtures of the u3d tests."""

from __future__ import annotations

import pytest
from u3d_scenes import segmented_scene

import u3d


@pytest.fixture
def scene() -> u3d.Scene:
    return segmented_scene()
