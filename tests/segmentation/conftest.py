"""A small reconstructed column, shared by the segmentation tests."""

from __future__ import annotations

import pytest

from publisher.config import ReconstructionSettings as Reconstruction
from publisher.stages.reconstruct import reconstruct


@pytest.fixture(scope="session")
def column_surface(small_column_cloud):
    surface, _ = reconstruct(small_column_cloud, Reconstruction(depth=7, threads=1))
    return surface
