"""docs/tutorial.ipynb runs from top to bottom (nbclient) without an error, and shows its pictures."""

import os
from pathlib import Path

import nbformat  # the dev extra: nbclient, nbformat, ipykernel
import pytest
from nbclient import NotebookClient

NOTEBOOK = Path(__file__).resolve().parents[2] / "docs" / "tutorial.ipynb"


@pytest.mark.slow
def test_tutorial_notebook_runs_without_error(tmp_path):
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    os.environ["GAITFORGE_TUTORIAL_OUT"] = str(tmp_path / "tutorial")
    try:
        # a cell that raises makes execute() raise CellExecutionError: the test fails with its traceback
        client = NotebookClient(notebook, timeout=300, kernel_name="python3",
                                resources={"metadata": {"path": str(tmp_path)}})
        client.execute()
    finally:
        os.environ.pop("GAITFORGE_TUTORIAL_OUT", None)
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    pictures = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(pictures) >= 4  # plan, ZMP, simulation, the report's ZMP picture: inline
    text = "".join(o.get("text", "") for o in outputs if o.get("output_type") == "stream")
    assert "0 falls" in text and "J " in text
    assert (tmp_path / "tutorial" / "report.html").stat().st_size > 100_000
