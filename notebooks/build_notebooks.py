"""Write the notebooks from their cell sources and execute them, saving the outputs.

    python notebooks/build_notebooks.py            # all notebooks, full settings
    ASM_QUICK=1 python notebooks/build_notebooks.py 01   # quick settings, only 01

The notebooks themselves are the deliverable (saved with outputs); this script keeps their
sources reviewable as plain Python and re-executes them in one command. Each notebook reads
``ASM_QUICK`` (set by the test suite) to run on small settings.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent


def _cells(source: str) -> list:
    """Split a source on lines '# %% [markdown]' / '# %%' into notebook cells."""
    cells, kind, buf = [], None, []

    def flush() -> None:
        text = "\n".join(buf).strip("\n")
        if kind == "markdown":
            lines = [line[2:] if line.startswith("# ") else line.lstrip("#") for line in buf]
            cells.append(nbformat.v4.new_markdown_cell("\n".join(lines).strip("\n")))
        elif kind == "code" and text:
            cells.append(nbformat.v4.new_code_cell(text))

    for line in source.splitlines():
        if line.startswith("# %% [markdown]"):
            flush()
            kind, buf = "markdown", []
        elif line.startswith("# %%"):
            flush()
            kind, buf = "code", []
        else:
            buf.append(line)
    flush()
    return cells


def build(name: str, execute: bool = True, timeout: int = 900) -> Path:
    src = (HERE / "src" / f"{name}.py").read_text()
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.cells = _cells(src)
    if execute:
        NotebookClient(
            nb, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": str(HERE)}}
        ).execute()
    out = HERE / f"{name}.ipynb"
    nbformat.write(nb, out)
    return out


def main(argv: list[str]) -> int:
    names = sorted(p.stem for p in (HERE / "src").glob("*.py"))
    if argv:
        names = [n for n in names if any(n.startswith(a) for a in argv)]
    for n in names:
        print(f"building {n} ...", flush=True)
        build(n)
    return 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    sys.exit(main(sys.argv[1:]))
