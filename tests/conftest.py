"""Shared pytest fixtures. BROAD data: STRAPDOWN_BROAD_DIR, then ../shared/data/broad; tests that
need it are skipped with a visible reason when neither exists, so a fresh clone still passes."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _broad_dir():
    env = os.environ.get("STRAPDOWN_BROAD_DIR")
    if env:
        return Path(env) if Path(env).is_dir() else None
    candidate = REPO.parent / "shared" / "data" / "broad"
    return candidate if candidate.is_dir() else None


@pytest.fixture(scope="session")
def broad_dir():
    d = _broad_dir()
    if d is None or not any(d.glob("*.mat")):
        pytest.skip("BROAD data not found: set STRAPDOWN_BROAD_DIR or put the trials in ../shared/data/broad")
    return d


@pytest.fixture
def output_dir():
    """Where tests leave artefacts (screenshots, logs) for a person to look at."""
    d = REPO / "test-output"
    d.mkdir(exist_ok=True)
    return d
