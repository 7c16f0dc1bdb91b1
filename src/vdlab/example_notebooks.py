"""The manual's worked examples as Jupyter notebooks, derived from their scripts.

A worked example is one Python script, ``docs/examples/NAME.py``: a module
docstring in Markdown (the title on its first line, then the question, the
theory and the answer), the imports, and the code, which top-level comment
lines of four or more dashes (``# ---- figures``) divide into sections. The
script is the only source; its notebook is derived from it when the manual is
built and when the tests run it, and is never edited or committed, so the two
cannot drift apart:

* a Markdown cell: the docstring (its first line as the title), and a line
  naming the script it comes from and the data files it reads;
* a code cell with the imports;
* a code cell per section: the script's lines from one section comment (kept
  as the cell's first line) to the next.

The code cells hold every line of the script after its docstring, in order
(only blank lines between sections are dropped), so a notebook that runs is
the script that runs. A script that reads a file names
it under ``docs/examples/data/``; the notebook finds it in a folder ``data``
beside itself (:func:`data_files` lists what to download with it).

The notebook is nbformat 4.5 JSON written with the standard library (the
format is plain JSON; the tests validate it with ``nbformat``). Cell ids are
the example's name and the cell's number, so a build is reproducible.
"""

from __future__ import annotations

import ast
import json
import re
import textwrap
from pathlib import Path

from vdlab.errors import InputError, Problem

__all__ = ["SECTION", "DATA_FOLDER", "script_doc", "script_cells", "notebook", "notebook_json", "data_files"]

SECTION = re.compile(r"^# -{4,}")  # a top-level section comment: "# ---- figures"
DATA_FOLDER = "data"  # beside the scripts, and beside a downloaded notebook
NBFORMAT = (4, 5)
KERNEL = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}


def _module(source: str, name: str) -> ast.Module:
    try:
        return ast.parse(source)
    except SyntaxError as exc:
        raise InputError([Problem(f"{name} line {exc.lineno}", f"is not valid Python: {exc.msg}")]) from exc


def script_doc(source: str) -> tuple[str, str]:
    """(title, body) of a script's module docstring: its first line (no final full stop) and the rest."""
    try:
        doc = ast.get_docstring(ast.parse(source)) or ""
    except SyntaxError:
        doc = ""
    lines = doc.strip().splitlines()
    if not lines:
        return "", ""
    return lines[0].strip().rstrip("."), textwrap.dedent("\n".join(lines[1:])).strip()


def script_cells(source: str, name: str = "<script>") -> list[str]:
    """The code cells of a script: its imports, then one cell per section (each a slice of its lines).

    The docstring is left out (it becomes the Markdown cell). A section begins
    at a comment line matching :data:`SECTION` outside every statement; blank
    lines at a cell's ends are dropped.
    """
    tree = _module(source, name)
    body = tree.body
    lines = source.splitlines()
    start = 0
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
            and isinstance(body[0].value.value, str):
        start = body[0].end_lineno  # the docstring's last line (1-based): the code starts after it
        body = body[1:]
    inside = set()  # lines of statements that span several lines: a "# ----" there is not a section
    for node in body:
        inside.update(range(node.lineno + 1, node.end_lineno + 1))
    cuts = [start]
    imports = 0
    while imports < len(body) and isinstance(body[imports], (ast.Import, ast.ImportFrom)):
        imports += 1
    if 0 < imports < len(body):
        cuts.append(body[imports].lineno - 1)
    for i, text in enumerate(lines, start=1):
        if i > start and i not in inside and SECTION.match(text):
            cuts.append(i - 1)
    cuts = sorted(set(cuts)) + [len(lines)]
    cells = ["\n".join(lines[a:b]).strip("\n") for a, b in zip(cuts, cuts[1:])]
    return [c for c in cells if c.strip()]


def data_files(script: Path) -> list[Path]:
    """The files of ``data/`` beside the script whose names the script's source holds."""
    folder = script.parent / DATA_FOLDER
    if not folder.is_dir():
        return []
    source = script.read_text(encoding="utf-8")
    return sorted(p for p in folder.iterdir() if p.is_file() and p.name in source)


def _intro(script: Path, source: str) -> str:
    title, body = script_doc(source)
    text = [f"# {title or script.stem.replace('_', ' ').capitalize()}"] + ([body] if body else [])
    data = data_files(script)
    note = (f"*This notebook is derived from the vdlab worked example `docs/examples/{script.name}`*; each code "
            "cell below is a section of that script. It needs vdlab installed in its kernel.")
    if data:
        note += (f" It reads {', '.join(f'`{DATA_FOLDER}/{p.name}`' for p in data)}: put "
                 f"{'that file' if len(data) == 1 else 'those files'} in a folder `{DATA_FOLDER}` beside the notebook.")
    return "\n\n".join(text + [note])


def _cell(kind: str, ident: str, text: str) -> dict:
    cell = {"cell_type": kind, "id": ident, "metadata": {}, "source": text.splitlines(keepends=True)}
    if kind == "code":
        cell.update(execution_count=None, outputs=[])
    return cell


def notebook(script: Path) -> dict:
    """The notebook of a worked example (nbformat 4.5, as a dict): the Markdown cell, then the code cells."""
    script = Path(script)
    source = script.read_text(encoding="utf-8")
    cells = [_cell("markdown", f"{script.stem}-0", _intro(script, source))]
    for k, code in enumerate(script_cells(source, script.name), start=1):
        cells.append(_cell("code", f"{script.stem}-{k}", code))
    return {"cells": cells, "metadata": {"kernelspec": KERNEL, "language_info": {"name": "python"}},
            "nbformat": NBFORMAT[0], "nbformat_minor": NBFORMAT[1]}


def notebook_json(script: Path) -> str:
    """:func:`notebook` as the text of an ``.ipynb`` file."""
    return json.dumps(notebook(script), indent=1, ensure_ascii=False) + "\n"
