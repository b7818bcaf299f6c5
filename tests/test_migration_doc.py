"""The code blocks of docs/migration.md run as written (the migration table is not prose only)."""

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[1] / "docs" / "migration.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


def test_the_page_has_its_examples():
    assert len(BLOCKS) == 4  # scikit-learn, hmmlearn, gmr, movement_primitives


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
@pytest.mark.parametrize("code", BLOCKS, ids=["sklearn", "hmmlearn", "gmr", "movement_primitives"])
def test_each_example_runs(code):
    exec(compile(code, str(DOC), "exec"), {})
