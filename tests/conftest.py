"""Shared fixtures: the default scenario, freshly loaded for each test. Under CI (CI set)
the property-based tests draw the same examples each run (hypothesis's derandomize), so a
submission is judged on one fixed sample; on a developer's machine they explore anew each
run, and the on-demand fuzz (scripts/fuzz_cli.py) explores the most."""

import os

import pytest
from hypothesis import settings

from vfm_drake.config import load_scenario

settings.register_profile("ci", derandomize=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture
def scenario():
    return load_scenario()
