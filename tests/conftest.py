import os
from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def shared_data(*parts: str) -> Path:
    """A path under ../shared/data; under CI a missing file fails the test, elsewhere it skips."""
    path = SHARED_DATA.joinpath(*parts)
    if not path.exists():
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(f"test data {path} is missing (CI needs ../shared/data beside the clone)")
        pytest.skip(f"test data {path} is not here (../shared/data beside the clone)")
    return path


@pytest.fixture
def data():
    return shared_data
