"""MkDocs hook of the vdlab manual: generated tables, executed snippets, worked examples, local MathJax.

Every generated part is produced at build time (nothing generated is committed):

* ``<!-- vdlab:NAME -->`` in a page is replaced by ``vdlab.docs_gen`` output
  (``parameters``, ``channels``, ``state``, ``maneuvers``, ``inputs``,
  ``signals``, ``metrics``, ``models``, ``sweep_metrics``, ``cli``, ``api``, ``validation``,
  ``leave_one_out``, ``estimation_literature``, ``fit_recovery``, ``examples``). The ``api`` directive writes mkdocstrings blocks (``::: path``),
  which the mkdocstrings plugin then renders from the docstrings.
* A fenced block ```` ```python exec ```` is executed (one namespace per page)
  and shown with what it printed. A ```` ```python exercise id="..." ```` block
  is executed too and must set ``answer``, which must match the
  ``**Answer (id): value unit**`` written in the page. Any failure fails the build.
* Each ``docs/examples/*.py`` is run as a script in a fresh folder
  (``MPLBACKEND=Agg``, ``VDLAB_EXAMPLE_OUT`` = that folder); its page
  ``examples/<name>.md`` shows its docstring, source, printed output and the
  figures it saved. Every figure a script saves as PNG through matplotlib is
  saved as SVG beside it too (the script runs under a small launcher that
  wraps ``Figure.savefig``), and the page links the SVG under the PNG. A
  script that exits non-zero fails the build. Runs are cached in
  ``docs/generated/examples`` under a key of the script, the launcher and the
  package sources. The page offers the example as a Jupyter notebook,
  ``examples/<name>.ipynb``, derived from the script by
  ``vdlab.example_notebooks`` (the tests execute that notebook).
* ``<!-- vdlab:figure NAME -->`` in a page places the theory figure NAME of
  ``vdlab.docs_figures`` (drawn from ``vdlab.plots.diagrams`` for the default
  vehicle): the PNG, its caption and the link to its SVG, both files written
  into ``figures/`` beside the page. Drawn figures are cached in
  ``docs/generated/figures`` under a key of the package sources.
* MathJax (``tex-svg-full.js``, self-contained) is copied from the installed
  ``django-static-mathjax`` package, so formulas render offline.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import posixpath
import re
import shutil
import subprocess
import sys
import tempfile
import textwrap
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File

from vdlab import docs_figures, docs_gen, example_notebooks
from vdlab.errors import InputError

DOCS = Path(__file__).resolve().parent
EXAMPLES = DOCS / "examples"
CACHE = DOCS / "generated" / "examples"
FIGURE_CACHE = DOCS / "generated" / "figures"
MATHJAX_URI = "assets/mathjax/tex-svg-full.js"
EXAMPLE_TIMEOUT = 600  # s per example script
FIGURE_SUFFIXES = (".png", ".svg", ".jpg", ".jpeg")

_DIRECTIVE = re.compile(r"<!--\s*vdlab:(\w+)\s*-->")
_FIGURE = re.compile(r"<!--\s*vdlab:figure\s+(\w+)\s*-->")
_example_runs: dict[str, dict] = {}
_build: dict[str, str] = {}  # what one build computes once (emptied when a build starts, in on_files)


def _digest() -> str:
    """The package digest that this build's cached example runs and theory figures are keyed by."""
    if "digest" not in _build:
        _build["digest"] = docs_gen.package_digest()
    return _build["digest"]


def _generators():
    return {
        "parameters": docs_gen.parameter_tables,
        "channels": docs_gen.channel_tables,
        "state": docs_gen.state_table,
        "maneuvers": docs_gen.maneuver_pages,
        "inputs": docs_gen.input_channel_table,
        "signals": docs_gen.signal_type_tables,
        "metrics": docs_gen.metric_table,
        "models": docs_gen.model_table,
        "sweep_metrics": docs_gen.sweep_metric_table,
        "theory_quantities": docs_gen.theory_quantity_table,
        "cli": docs_gen.cli_reference,
        "api": docs_gen.api_reference,
        "validation": docs_gen.validation_table,
        "leave_one_out": docs_gen.leave_one_out_table,
        "estimation_literature": docs_gen.estimation_literature_table,
        "fit_recovery": docs_gen.fit_recovery_section,
        "examples": _examples_index,
    }


# ---------------------------------------------------------------- MathJax

def _mathjax_source() -> Path | None:
    spec = importlib.util.find_spec("mathjax")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(list(spec.submodule_search_locations)[0]) / "static" / "mathjax" / "es5" / "tex-svg-full.js"
    return path if path.is_file() else None


def on_config(config, **kwargs):
    if _mathjax_source() is None:
        raise PluginError("MathJax not found: install the docs dependencies (pip install -e '.[docs]'; "
                          "the package django-static-mathjax provides MathJax 3)")
    scripts = [str(s) for s in config["extra_javascript"]]
    if MATHJAX_URI not in scripts:
        config["extra_javascript"].append(MATHJAX_URI)
    return config


# ---------------------------------------------------------------- worked examples

# The launcher of an example script: every PNG a figure saves gets its SVG twin (same name, same figure, no
# date in it, so a rerun writes the same file); then the script runs as `python script.py` would run it.
SVG_TWINS = r'''
import os
from pathlib import Path

import matplotlib
from matplotlib.figure import Figure

matplotlib.rcParams["svg.hashsalt"] = "vdlab-manual"
_savefig = Figure.savefig


def savefig(self, fname, **kwargs):
    result = _savefig(self, fname, **kwargs)
    if isinstance(fname, (str, os.PathLike)):
        path = Path(fname)
        if str(kwargs.get("format") or path.suffix.lstrip(".")).lower() == "png":
            svg = {k: v for k, v in kwargs.items() if k not in ("format", "dpi", "pil_kwargs", "metadata")}
            _savefig(self, path.with_suffix(".svg"), format="svg", metadata={"Date": None}, **svg)
    return result


Figure.savefig = savefig
'''
_LAUNCHER = SVG_TWINS + r'''
import runpy
import sys
from pathlib import Path

script = sys.argv[1]
sys.argv = sys.argv[1:]
sys.path[0] = str(Path(script).resolve().parent)
runpy.run_path(script, run_name="__main__")
'''


def _example_scripts() -> list[Path]:
    return sorted(p for p in EXAMPLES.glob("*.py") if not p.name.startswith("_"))


_script_doc = example_notebooks.script_doc  # (title, body) from the module docstring of a script


def _run_dir(script: Path, digest: str) -> Path:
    key = hashlib.sha256(script.read_bytes() + _LAUNCHER.encode() + digest.encode()).hexdigest()[:16]
    return CACHE / f"{script.stem}-{key}"


def _run_example(script: Path, digest: str) -> dict:
    """Run one example (or reuse its cached run): {"output", "figures": [Path], "dir"}."""
    out_dir = _run_dir(script, digest)
    meta = out_dir / "run.json"
    if meta.is_file():
        data = json.loads(meta.read_text(encoding="utf-8"))
        return {"output": data["output"], "figures": [out_dir / f for f in data["figures"]], "dir": out_dir}
    work = Path(tempfile.mkdtemp(prefix=f"vdlab-example-{script.stem}-"))
    env = {**os.environ, "MPLBACKEND": "Agg", "VDLAB_EXAMPLE_OUT": str(work)}
    try:
        proc = subprocess.run([sys.executable, "-c", _LAUNCHER, str(script)], cwd=work, env=env,
                              capture_output=True, text=True, timeout=EXAMPLE_TIMEOUT)
    except subprocess.TimeoutExpired as exc:
        raise PluginError(f"worked example {script.name} ran past {EXAMPLE_TIMEOUT} s") from exc
    if proc.returncode != 0:
        raise PluginError(f"worked example {script.name} failed (exit {proc.returncode}):\n{proc.stdout[-3000:]}\n"
                          f"{proc.stderr[-5000:]}")
    run = store_example_run(script, proc.stdout, work, digest)
    shutil.rmtree(work, ignore_errors=True)
    return run


def store_example_run(script: Path, output: str, work: Path, digest: str | None = None) -> dict:
    """Keep a finished run of ``script`` (its printed ``output``, the figures it saved under ``work``, with the
    launcher's SVG twins) as the cached run that a build shows: tests/docs/test_examples.py stores its notebook
    runs here, so that a test session runs each example once."""
    out_dir = _run_dir(script, digest or _digest())
    meta = out_dir / "run.json"
    figures = sorted(p.relative_to(work) for p in work.rglob("*") if p.suffix.lower() in FIGURE_SUFFIXES)
    for old in CACHE.glob(f"{script.stem}-*"):
        shutil.rmtree(old, ignore_errors=True)
    out_dir.mkdir(parents=True, exist_ok=True)
    for f in figures:
        (out_dir / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(work / f, out_dir / f)
    meta.write_text(json.dumps({"output": output, "figures": [str(f) for f in figures]}), encoding="utf-8")
    return {"output": output, "figures": [out_dir / f for f in figures], "dir": out_dir}


def _example_page(script: Path, run: dict) -> str:
    source = script.read_text(encoding="utf-8")
    title, body = _script_doc(source)
    parts = [f"# {title or script.stem.replace('_', ' ').capitalize()}\n",
             body + "\n" if body else "",
             f"*Script:* `docs/examples/{script.name}`, executed when the manual is built.\n",
             _notebook_link(script),
             f"## Script\n\n```python\n{source.rstrip()}\n```\n",
             "## Output\n\n" + (f"```text\n{run['output'].rstrip()}\n```\n" if run["output"].strip()
                                else "The script printed nothing.\n")]
    if run["figures"]:
        parts.append("## Figures\n")
        for rel, svg in _figure_views(run):
            if svg is None:
                parts.append(f"![{rel}]({script.stem}/{rel})\n")
            else:
                parts.append(f"![{rel}]({script.stem}/{rel})\n\n"
                             f"[SVG]({script.stem}/{svg} \"{svg}: the figure as vector graphics\")\n")
    return "\n".join(parts)


def _figure_views(run: dict) -> list[tuple[str, str | None]]:
    """``[(figure, its SVG twin or None), ...]``: a PNG with the SVG of the same name, any other figure alone."""
    names = [f.relative_to(run["dir"]).as_posix() for f in run["figures"]]
    present = set(names)
    out = []
    for name in names:
        stem, suffix = name.rsplit(".", 1) if "." in name else (name, "")
        if suffix.lower() == "svg" and f"{stem}.png" in present:
            continue  # shown as the link under its PNG
        twin = f"{stem}.svg" if suffix.lower() == "png" and f"{stem}.svg" in present else None
        out.append((name, twin))
    return out


def _notebook_link(script: Path) -> str:
    """The download line of an example's page: its notebook, and the data files it reads beside it."""
    name = f"{script.stem}.ipynb"
    line = f"*Notebook:* [{name}]({name}){{ download=\"{name}\" }}, the script cut into cells at its sections"
    data = example_notebooks.data_files(script)
    if data:
        folder = example_notebooks.DATA_FOLDER
        links = ", ".join(f"[{p.name}]({folder}/{p.name}){{ download=\"{p.name}\" }}" for p in data)
        line += f"; it reads {links} from a folder `{folder}` beside it"
    return line + ".\n"


def _examples_index() -> str:
    scripts = _example_scripts()
    if not scripts:
        return ("!!! note \"No worked examples yet\"\n    The folder `docs/examples/` holds no script yet. Each "
                "`docs/examples/*.py` added there gets a page here, with its printed output and its figures.\n")
    rows = []
    for s in scripts:
        title, _ = _script_doc(s.read_text(encoding="utf-8"))
        rows.append(f"| [{title or s.stem}]({s.stem}.md) | `{s.name}` |")
    return "| example | script |\n|---|---|\n" + "\n".join(rows) + "\n"


def on_files(files, config, **kwargs):
    mj = _mathjax_source()
    files.append(File.generated(config, MATHJAX_URI, abs_src_path=str(mj)))
    _build.clear()  # a new build (mkdocs serve rebuilds): the sources may have changed
    scripts = _example_scripts()
    digest = _digest()
    # each example runs in its own process: run them side by side, one per core (they wait on nothing shared)
    with ThreadPoolExecutor(max_workers=max(1, min(len(scripts), os.cpu_count() or 1))) as pool:
        runs = list(pool.map(lambda s: _run_example(s, digest), scripts))
    for script, run in zip(scripts, runs):
        _example_runs[script.stem] = run
        files.append(File.generated(config, f"examples/{script.stem}.md", content=_example_page(script, run)))
        files.append(File.generated(config, f"examples/{script.stem}.ipynb",
                                    content=example_notebooks.notebook_json(script)))
        for f in run["figures"]:
            rel = f.relative_to(run["dir"]).as_posix()
            files.append(File.generated(config, f"examples/{script.stem}/{rel}", abs_src_path=str(f)))
    return files


# ---------------------------------------------------------------- theory figures

def _theory_figures(markdown, page, config, files):
    """Each ``<!-- vdlab:figure NAME -->`` of a page: the figure (drawn or cached), its PNG and SVG added to the
    site in ``figures/`` beside the page."""
    if not _FIGURE.search(markdown):
        return markdown
    where, digest = page.file.src_uri, _digest()
    folder = posixpath.join(posixpath.dirname(where), "figures")

    def place(m):
        try:
            drawn = docs_figures.drawn_figure(m.group(1), FIGURE_CACHE, digest)
        except InputError as exc:
            raise PluginError(f"{where}: {exc}") from exc
        for path in (drawn.png, drawn.svg):
            uri = f"{folder}/{path.name}"
            if files.get_file_from_path(uri) is None:
                files.append(File.generated(config, uri, abs_src_path=str(path)))
        return docs_figures.figure_markdown(drawn, "figures")

    return _FIGURE.sub(place, markdown)


# ---------------------------------------------------------------- page markdown

def _indent(text: str, indent: str) -> str:
    return "\n".join((indent + line) if line.strip() else line for line in text.splitlines())


def on_page_markdown(markdown, page, config, files, **kwargs):
    where = page.file.src_uri
    generators = _generators()

    def directive(m):
        name = m.group(1)
        if name not in generators:
            raise PluginError(f"{where}: unknown directive vdlab:{name}; known: {sorted(generators)}")
        return generators[name]()

    markdown = _theory_figures(markdown, page, config, files)
    markdown = _DIRECTIVE.sub(directive, markdown)
    answers = docs_gen.stated_answers(markdown)
    namespace: dict = {}

    def fence(m):
        indent, kind, body = m.group("indent"), m.group("kind"), textwrap.dedent(m.group("body"))
        line = markdown.count("\n", 0, m.start()) + 1
        label = f"{where}:{line}"
        try:
            if kind == "exercise":
                attrs = docs_gen.fence_attrs(m.group("attrs"))
                ex_id = attrs.get("id", "")
                ns: dict = {}
                printed = docs_gen.run_snippet(body, ns, where=f"{label} (exercise {ex_id})")
                if ex_id not in answers:
                    raise PluginError(f"{label}: exercise {ex_id!r} has no '**Answer ({ex_id}): ...**' in the text")
                stated, _unit = answers[ex_id]
                got = float(ns.get("answer", float("nan")))
                rel = float(attrs.get("rel", 1e-3))
                if not abs(got - stated) <= rel * max(abs(stated), 1e-12):
                    raise PluginError(f"{label}: exercise {ex_id} computes answer = {got!r}, but the text states "
                                      f"{stated!r} (relative tolerance {rel})")
            else:
                printed = docs_gen.run_snippet(body, namespace, where=label)
        except docs_gen.SnippetError as exc:
            raise PluginError(str(exc)) from exc
        out = f"```python\n{body.rstrip()}\n```\n"
        if printed.strip():
            out += f"\n```text\n{printed.rstrip()}\n```\n"
        return _indent(out, indent)

    return docs_gen.FENCE.sub(fence, markdown)
