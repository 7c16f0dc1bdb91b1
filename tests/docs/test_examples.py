"""The manual's worked examples run as their Jupyter notebooks, each in one kernel.

Each ``docs/examples/*.py`` is turned into its notebook (``vdlab.example_notebooks``,
the one the manual offers for download) and executed with nbclient in an
IPython kernel started in a fresh folder, with ``MPLBACKEND=Agg`` and
``VDLAB_EXAMPLE_OUT`` set to it (as ``docs/hooks.py`` runs the script). The
notebook's cells are the script's sections, so its run is the script's run: a
script asserts the agreement between theory and simulation it claims, with the
tolerance and its reason stated in the script, and a cell that raises here is
theory and simulation drifting apart (or a notebook that does not run). Every
example must also print its numbers and save at least one figure for its page.
One kernel per notebook: its first simulation loads the compiled run loop
from numba's cache, as a script's process does.

The kernel starts with the manual build's launcher wrap of ``Figure.savefig``
(``docs/hooks.py``: an SVG twin of every PNG), and a run that passes is stored
as the build's cached run of the script (``hooks.store_example_run``): the
manual's build in the same session (tests/docs/test_docs.py, run after this
module) shows these runs instead of running every example a second time.
"""

import ast
import importlib.util
import os
import shutil
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

from vdlab import example_notebooks
from vdlab.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"
SCRIPTS = sorted(p for p in EXAMPLES.glob("*.py") if not p.name.startswith("_"))
TIMEOUT = 600  # s per cell, the manual build's limit per example (docs/hooks.py)
HOOKS = EXAMPLES.parent / "hooks.py"


def _hooks():
    """The manual's build hooks (docs/hooks.py), or None without the docs dependencies (no build to share with)."""
    if importlib.util.find_spec("mkdocs") is None:
        return None
    spec = importlib.util.spec_from_file_location("vdlab_manual_hooks", HOOKS)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


HOOKS_MODULE = _hooks()


def _execute(script: Path, folder: Path) -> nbformat.NotebookNode:
    """Run the example's notebook in a kernel whose working folder is ``folder``; return it with its outputs."""
    nb = nbformat.reads(example_notebooks.notebook_json(script), as_version=4)  # the .ipynb the manual offers
    nbformat.validate(nb)
    data = example_notebooks.data_files(script)
    if data:  # as a download lays them out: data/ beside the notebook
        (folder / example_notebooks.DATA_FOLDER).mkdir()
        for f in data:
            shutil.copy2(f, folder / example_notebooks.DATA_FOLDER / f.name)
    env = {**os.environ, "MPLBACKEND": "Agg", "VDLAB_EXAMPLE_OUT": str(folder)}
    extra = ["--HistoryManager.enabled=False"]  # no history database to write
    if HOOKS_MODULE is not None:  # the build's SVG twins, run in a namespace of their own (no name left to the cells)
        twins = folder.parent / f"{folder.name}-svg-twins.py"
        twins.write_text(HOOKS_MODULE.SVG_TWINS, encoding="utf-8")
        extra.append(f"--IPKernelApp.exec_lines=exec(open({str(twins)!r}).read(), {{'__name__': 'svg_twins'}})")
    client = NotebookClient(nb, timeout=TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(folder)}},
                            extra_arguments=extra)
    client.execute(env=env)
    return nb


def _printed(nb) -> str:
    return "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs
                   if o.output_type == "stream" and o.name == "stdout")


def test_there_are_worked_examples():
    assert SCRIPTS, f"no worked example in {EXAMPLES}"


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_notebook_runs_and_agrees(script, tmp_path):
    try:
        nb = _execute(script, tmp_path)
    except CellExecutionError as exc:
        pytest.fail(f"{script.name}, run as its notebook, failed:\n{str(exc)[-6000:]}")
    assert all(c.execution_count for c in nb.cells if c.cell_type == "code"), "a cell was not run"
    assert _printed(nb).strip(), f"{script.name} printed nothing"
    figures = [p for p in tmp_path.rglob("*") if p.suffix.lower() in (".png", ".svg")]
    assert figures, f"{script.name} saved no figure in VDLAB_EXAMPLE_OUT"
    if HOOKS_MODULE is not None:
        twins = {p.with_suffix(".svg") for p in figures if p.suffix.lower() == ".png"}
        assert twins <= set(figures), f"{script.name}: a PNG without the SVG twin the manual links"
        HOOKS_MODULE.store_example_run(script, _printed(nb), tmp_path)


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_has_a_title_and_text(script):
    doc = ast.get_docstring(ast.parse(script.read_text(encoding="utf-8"))) or ""
    lines = doc.strip().splitlines()
    assert lines and lines[0].strip(), f"{script.name} has no docstring title"
    assert len("\n".join(lines[1:]).strip()) > 200, f"{script.name} does not explain its question and theory"


def _nonblank(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip()]


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_notebook_is_the_script(script):
    source = script.read_text(encoding="utf-8")
    nb = example_notebooks.notebook(script)
    nbformat.validate(nbformat.from_dict(nb))
    intro, *code = nb["cells"]
    title, body = example_notebooks.script_doc(source)
    assert intro["cell_type"] == "markdown" and "".join(intro["source"]).startswith(f"# {title}\n\n{body}\n\n")
    assert code and all(c["cell_type"] == "code" for c in code)
    # every line after the docstring, in order: only blank lines between the cells are left out
    after_docstring = source.split('"""', 2)[2]
    assert _nonblank("\n".join("".join(c["source"]) for c in code)) == _nonblank(after_docstring)
    first = ast.parse("".join(code[0]["source"])).body
    assert first and all(isinstance(n, (ast.Import, ast.ImportFrom)) for n in first), "the first cell: the imports"
    for c in code[2:]:
        assert example_notebooks.SECTION.match(c["source"][0]), c["source"][0]


def test_notebook_cells_follow_the_sections():
    source = ('"""Title.\n\nBody."""\n\nimport os\n\nX = """\n# ---- not a section (inside a string)\n"""\n'
              '# a comment\nY = 1\n\n# ---- figures\nprint(X)\n# -- too short to be a section\n\n'
              '# ------------------ agreement\nassert Y == 1\n')
    cells = example_notebooks.script_cells(source)
    assert cells == ["import os",
                     'X = """\n# ---- not a section (inside a string)\n"""\n# a comment\nY = 1',
                     "# ---- figures\nprint(X)\n# -- too short to be a section",
                     "# ------------------ agreement\nassert Y == 1"]
    assert example_notebooks.script_cells("print(1)\n") == ["print(1)"]  # no docstring, no imports: one cell
    with pytest.raises(InputError, match="broken.py line 2: is not valid Python"):
        example_notebooks.script_cells("x = 1\nif x\n", "broken.py")


def test_notebook_names_the_data_it_reads(tmp_path):
    script = EXAMPLES / "braking_distribution.py"
    data = example_notebooks.data_files(script)
    assert [p.name for p in data] == ["course_valve_car.toml"]
    intro = "".join(example_notebooks.notebook(script)["cells"][0]["source"])
    assert "`data/course_valve_car.toml`" in intro
    lone = tmp_path / "lone.py"
    lone.write_text('"""A lone example.\n\nIt reads nothing."""\nprint(1)\n', encoding="utf-8")
    assert example_notebooks.data_files(lone) == []
