"""Shared fixtures: the default scenario, freshly loaded for each test."""

import pytest

from vfm_drake.config import load_scenario


@pytest.fixture
def scenario():
    return load_scenario()
