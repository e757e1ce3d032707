"""The README's Python example runs as written (with a shorter simulation)."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.slow
def test_readme_python_example_runs():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README has no Python example"
    code = blocks[0].replace("duration=30.0", "duration=2.0")
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - our own README
    assert namespace["result"].best_score > float("-inf")
    assert namespace["better"].hip_vector != namespace["params"].hip_vector
    assert namespace["sim"].summary()["time_s"] > 0
