"""Output folders for the report tests, made once per session by the real commands."""

import pytest

from gaitforge.cli import main


@pytest.fixture(scope="session")
def runs(tmp_path_factory):
    """A folder of two runs: a plan (figures, GIF, CSVs) and a judgement (ZMP picture and CSV)."""
    root = tmp_path_factory.mktemp("runs")
    assert main(["plan", "--robot", "nao-thesis", "--steps", "4", "--out", str(root / "plan")]) == 0
    assert main(["zmp", "--robot", "nao-thesis", "--steps", "4", "--period", "1.0", "--out", str(root / "zmp")]) == 0
    return root
