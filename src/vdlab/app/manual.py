"""The manual as the app serves it: the site that ``make docs`` builds, else each page rendered here.

The app's links name manual pages as ``/docs/<page>.md[#anchor]``. When the
MkDocs site has been built (``site/`` beside ``docs/``, ``make docs``), such a
link is redirected to the built page (``/manual/<page>.html``: executed
examples, formulas, search). Without a built site the page is rendered here
from its Markdown: the ``<!-- vdlab:NAME -->`` directives become the tables
that :mod:`vdlab.docs_gen` generates from the declarations (the same functions
the MkDocs hook calls), and the Markdown becomes HTML with the extensions of
``mkdocs.yml``. Code blocks that the build executes are shown as code; the
page says where the complete manual comes from. Nothing here executes code of
a page.

Only ``.md`` files inside ``docs/`` and files inside ``site/`` are served,
by names checked against the folder after links are resolved.
"""

from __future__ import annotations

import html as html_text
import importlib.util
import logging
import re
from functools import lru_cache
from pathlib import Path

import vdlab

log = logging.getLogger(__name__)

DOCS_ROUTE = "/docs/"
SITE_ROUTE = "/manual/"
_DIRECTIVE = re.compile(r"<!--\s*vdlab:(\w+)\s*-->")
_API_BLOCK = re.compile(r"^:::[ \t]*([\w.]+)[^\n]*\n(?:[ \t]+[^\n]*\n)*", re.M)  # mkdocstrings: "::: module" + options
_EXTENSIONS = ("admonition", "attr_list", "def_list", "footnotes", "md_in_html", "tables", "toc")
_OPTIONAL_EXTENSIONS = ("pymdownx.details", "pymdownx.superfences")  # with the docs extra (mkdocs-material)
STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 0 auto; padding: 0 1em 3em; font-size: 15px;
       line-height: 1.5; color: #1d1d1d; }
header.manual-bar { border-bottom: 1px solid #ddd; padding: 6px 0; margin-bottom: 8px; font-size: 13px; color: #555; }
table { border-collapse: collapse; margin: 8px 0; font-size: 13px; }
td, th { border: 1px solid #ddd; padding: 2px 6px; vertical-align: top; text-align: left; }
code { background: #f3f3f3; padding: 0 2px; } pre { background: #f6f6f6; padding: 8px; overflow-x: auto; }
.admonition { border-left: 4px solid #1a56b0; background: #eef2f7; padding: 4px 10px; margin: 8px 0; }
.admonition-title { font-weight: bold; margin: 2px 0; }
a.headerlink { visibility: hidden; margin-left: 4px; text-decoration: none; }
h1:hover a.headerlink, h2:hover a.headerlink, h3:hover a.headerlink, h4:hover a.headerlink { visibility: visible; }
"""


def root() -> Path:
    """The source tree holding ``docs/`` (and ``site/`` once built)."""
    return Path(vdlab.__file__).resolve().parents[2]


def docs_dir() -> Path:
    return root() / "docs"


def site_dir() -> Path:
    return root() / "site"


def _inside(folder: Path, page: str) -> Path | None:
    """``folder / page`` when it is a file inside ``folder`` (links resolved, no ``..``), else None."""
    if not isinstance(page, str) or "\x00" in page or len(page) > 300:
        return None
    parts = Path(page).parts
    if ".." in parts or Path(page).is_absolute():
        return None
    path = (folder / page).resolve()
    if not path.is_relative_to(folder.resolve()) or not path.is_file():
        return None
    return path


def page_exists(page: str) -> bool:
    """Whether ``page`` (``vehicle-data.md``) is a page of the manual (what a ``/docs/`` link may name)."""
    return page.endswith(".md") and _inside(docs_dir(), page) is not None


def built_page(page: str) -> str | None:
    """The built site's page for ``page`` (``vehicle-data.html``), when ``make docs`` has built it."""
    name = page[:-3] + ".html"
    return name if _inside(site_dir(), name) is not None else None


def _generators() -> dict:
    from vdlab import docs_gen

    return {"parameters": docs_gen.parameter_tables, "channels": docs_gen.channel_tables,
            "state": docs_gen.state_table, "maneuvers": docs_gen.maneuver_pages,
            "inputs": docs_gen.input_channel_table, "signals": docs_gen.signal_type_tables,
            "metrics": docs_gen.metric_table, "models": docs_gen.model_table,
            "sweep_metrics": docs_gen.sweep_metric_table, "cli": docs_gen.cli_reference,
            "validation": docs_gen.validation_table, "leave_one_out": docs_gen.leave_one_out_table}


def expand(markdown_text: str) -> str:
    """The page's Markdown with each generated part in place (the MkDocs hook's directives)."""
    generators = _generators()

    def one(match):
        name = match.group(1)
        fn = generators.get(name)
        if fn is None:
            return (f"\n!!! note \"Generated at build time\"\n    This part ({name}) is made when the manual is "
                    "built: run `make docs` for the complete manual.\n")
        try:
            return "\n" + fn() + "\n"
        except Exception as exc:  # a generator that fails must not take the page down
            log.warning("manual: generator %s failed: %s", name, exc)
            return f"\n!!! warning \"Not available\"\n    The {name} table could not be generated ({exc}).\n"

    def api(match):
        return (f"\n!!! note \"API reference of `{match.group(1)}`\"\n    Made from the docstrings when the manual is "
                "built: run `make docs` for the complete manual (or `help()` in Python).\n\n")

    return _API_BLOCK.sub(api, _DIRECTIVE.sub(one, markdown_text))


def _title(text: str, page: str) -> str:
    for line in text.splitlines():
        if line.startswith("# "):
            return re.sub(r"\s*\{#.*\}\s*$", "", line[2:]).strip()
    return page


@lru_cache(maxsize=32)
def _rendered(page: str, stamp: int) -> str:
    import markdown

    source = (docs_dir() / page).read_text(encoding="utf-8")
    extensions = list(_EXTENSIONS) + [e for e in _OPTIONAL_EXTENSIONS if importlib.util.find_spec(e) is not None]
    body = markdown.markdown(expand(source), extensions=extensions,
                             extension_configs={"toc": {"permalink": True}})
    title = html_text.escape(_title(source, page))
    up = "../" * page.count("/")
    bar = (f'<header class="manual-bar">vdlab user manual {html_text.escape(vdlab.__version__)} · '
           f'<a href="{up}index.md">contents</a> · rendered by the app from docs/{html_text.escape(page)} '
           "with its generated tables; <code>make docs</code> builds the complete manual (executed examples, "
           "formulas, search), which the app then serves instead.</header>")
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{title} — vdlab manual</title>'
            f"<style>{STYLE}</style></head><body>{bar}<main>{body}</main></body></html>")


def render(page: str) -> str:
    """The HTML of manual page ``page`` rendered from its Markdown (cached per version of the file)."""
    path = docs_dir() / page
    return _rendered(page, path.stat().st_mtime_ns)


def install(server) -> None:
    """The routes ``/docs/<page>.md`` (built page, else rendered) and ``/manual/<file>`` (the built site)."""
    from flask import Response, redirect, send_from_directory

    def missing(what: str):
        text = (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>not in the manual</title>"
                f"<style>{STYLE}</style></head><body><p>{html_text.escape(what)} is not a page of the vdlab manual. "
                f"<a href='{DOCS_ROUTE}index.md'>The manual's contents</a>.</p></body></html>")
        return Response(text, status=404, mimetype="text/html")

    @server.route(f"{DOCS_ROUTE}<path:page>")
    def manual_page(page):
        if not page_exists(page):
            return missing(f"docs/{page}")
        built = built_page(page)
        if built is not None:
            return redirect(f"{SITE_ROUTE}{built}", code=302)  # the browser keeps the #anchor
        return Response(render(page), mimetype="text/html")

    @server.route(f"{SITE_ROUTE}<path:name>")
    def manual_site(name):
        path = _inside(site_dir(), name)
        if path is None:
            return missing(f"site/{name}")
        return send_from_directory(site_dir(), path.relative_to(site_dir().resolve()).as_posix())
