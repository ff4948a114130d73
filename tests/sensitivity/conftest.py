"""Shared problem dicts of the sensitivity tests."""

from __future__ import annotations

import pytest


@pytest.fixture
def normal_problem() -> dict:
    """Three independent normal inputs (means 1, 2, 3; CoVs 0.2, 0.25, 0.1)."""
    return {
        "num_vars": 3,
        "names": ["x1", "x2", "x3"],
        "bounds": [[1.0, 0.2], [2.0, 0.5], [3.0, 0.3]],
        "dists": ["norm", "norm", "norm"],
    }
