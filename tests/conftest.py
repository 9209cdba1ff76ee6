"""The `slow` marker (pyproject.toml): such tests run only with SURF_ENV_SLOW=1, so that the
default suite stays within its time budget on a 2-core machine."""

import os

import pytest


def pytest_collection_modifyitems(config, items):
    if os.environ.get("SURF_ENV_SLOW"):
        return
    skip = pytest.mark.skip(reason="slow: run with SURF_ENV_SLOW=1")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)
