"""Griffe extension of the manual's API reference: the reStructuredText parts of vdlab's docstrings as Markdown.

vdlab's docstrings are numpydoc with a few reStructuredText constructs that
read well in ``help()`` but not in Markdown. Before mkdocstrings renders a
docstring, this extension rewrites

* cross-reference roles (``:func:`name```, ``:class:`~vdlab.x.Y```, ``:mod:``,
  ``:data:``, ``:attr:``, ``:meth:``, ``:exc:``, ``:obj:``, ``:const:``) into
  optional cross-references: a link where the reference documents the
  target, plain code where it does not (a relative name is looked up in the
  docstring's own module);
* ``.. math::`` directives into display math (``$$ ... $$``, rendered by
  arithmatex and MathJax) and ``:math:`x``` into inline math;
* doctest blocks (paragraphs that start with ``>>>``) into ``pycon`` code blocks;
* simple tables (``=====  =====`` rules) into Markdown tables;
* an underlined title that is not a numpydoc section (``Exports`` over
  ``-------``) into a bold line, where Markdown would make it a heading;
* double backticks in the type of a numpydoc parameter line (``name : type``),
  which mkdocstrings already shows as code, into plain text.

Loaded by mkdocstrings-python (``extensions`` in ``mkdocs.yml``); the source
files are not changed.
"""

from __future__ import annotations

import functools
import html
import re
import textwrap

import griffe

_ROLE = re.compile(r":(?:py:)?(?P<kind>func|class|mod|data|attr|meth|exc|obj|const):`(?P<tilde>~)?(?P<target>[^`]+)`")
_MATH_ROLE = re.compile(r":math:`(?P<tex>[^`]+)`")
_MATH_DIRECTIVE = re.compile(r"^(?P<indent>[ \t]*)\.\. math::[ \t]*$")
_RULE = re.compile(r"^[ \t]*=+(?:[ \t]+=+)+[ \t]*$")
_PARAMETER_LINE = re.compile(r"^(?P<head>[ \t]*[\w*][\w*, ]* : )(?P<type>.*``.*)$")
_UNDERLINE = re.compile(r"^[ \t]*-{3,}[ \t]*$")
NUMPYDOC_SECTIONS = {"parameters", "other parameters", "returns", "yields", "receives", "raises", "warns",
                     "warnings", "see also", "notes", "references", "examples", "attributes", "methods",
                     "functions", "classes", "modules", "deprecated", "type aliases", "type parameters"}


@functools.lru_cache(maxsize=1)
def _public_names() -> dict[str, str]:
    """``vdlab.simulate`` -> ``vdlab.sim.simulate.simulate``: where the API reference documents each public name."""
    from vdlab import docs_gen

    return {f"vdlab.{name}": path for name, path, _kind in docs_gen.public_api()}


def _role(match: re.Match, module: str) -> str:
    target = match["target"].strip()
    title = target.rsplit(".", 1)[-1] if match["tilde"] else target
    identifier = target if target.startswith("vdlab") or not module else f"{module}.{target}"
    identifier = _public_names().get(identifier, identifier)
    return (f'<autoref identifier="{html.escape(identifier, quote=True)}" optional>'
            f"<code>{html.escape(title)}</code></autoref>")


def _math_blocks(lines: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(lines):
        m = _MATH_DIRECTIVE.match(lines[i])
        if not m:
            out.append(lines[i])
            i += 1
            continue
        indent = m["indent"]
        i += 1
        body: list[str] = []
        while i < len(lines) and (not lines[i].strip() or len(lines[i]) - len(lines[i].lstrip()) > len(indent)):
            body.append(lines[i])
            i += 1
        while body and not body[-1].strip():
            body.pop()
        tex = textwrap.dedent("\n".join(body)).strip("\n")
        out += [indent + "$$", *(indent + line for line in tex.splitlines()), indent + "$$", ""]
    return out


def _doctest_blocks(lines: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(lines):
        stripped = lines[i].lstrip()
        starts_paragraph = i == 0 or not lines[i - 1].strip()
        if not (stripped.startswith(">>>") and starts_paragraph):
            out.append(lines[i])
            i += 1
            continue
        indent = lines[i][: len(lines[i]) - len(stripped)]
        block = []
        while i < len(lines) and lines[i].strip():
            block.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i].lstrip())
            i += 1
        out += [indent + "```pycon", *(indent + line for line in block), indent + "```"]
    return out


def _cells(line: str, spans: list[tuple[int, int]]) -> list[str]:
    cells = []
    for k, (start, end) in enumerate(spans):
        stop = spans[k + 1][0] if k + 1 < len(spans) else len(line)
        cells.append(line[start:stop].strip() if k + 1 < len(spans) else line[start:].strip())
    return cells


def _simple_tables(lines: list[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(lines):
        if not _RULE.match(lines[i]):
            out.append(lines[i])
            i += 1
            continue
        rule = lines[i]
        spans = [(m.start(), m.end()) for m in re.finditer(r"=+", rule)]
        rules_seen = 1
        rows: list[list[str]] = []
        header: list[str] | None = None
        i += 1
        while i < len(lines) and rules_seen < 3:
            line = lines[i]
            i += 1
            if _RULE.match(line):
                rules_seen += 1
                if rules_seen == 2:
                    header, rows = (rows[0] if rows else None), []
                continue
            if not line.strip():
                continue
            cells = _cells(line, spans)
            if rows and not cells[0]:  # a continuation line: its text belongs to the row above
                rows[-1] = [f"{a} {b}".strip() for a, b in zip(rows[-1], cells)]
            else:
                rows.append(cells)
        indent = rule[: len(rule) - len(rule.lstrip())]
        header = header or [""] * len(spans)
        out.append(indent + "| " + " | ".join(header) + " |")
        out.append(indent + "|" + "|".join("---" for _ in spans) + "|")
        out += [indent + "| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows]
        out.append("")
    return out


def _titles(lines: list[str]) -> list[str]:
    out: list[str] = []
    for k, line in enumerate(lines):
        nxt = lines[k + 1] if k + 1 < len(lines) else ""
        if (line.strip() and _UNDERLINE.match(nxt) and len(nxt.strip()) == len(line.strip())
                and line.strip().lower() not in NUMPYDOC_SECTIONS):
            out.append(line[: len(line) - len(line.lstrip())] + f"**{line.strip()}**")
            out.append("")
        elif _UNDERLINE.match(line) and out and out[-1] == "" and len(out) >= 2 and out[-2].strip().startswith("**") \
                and len(line.strip()) == len(out[-2].strip()) - 4:
            continue  # the underline of the title just rewritten
        else:
            out.append(line)
    return out


def markdown_of(text: str, module: str = "") -> str:
    """The docstring ``text`` with its reStructuredText constructs rewritten as Markdown (see the module)."""
    lines = text.splitlines()
    lines = _titles(_simple_tables(_doctest_blocks(_math_blocks(lines))))
    lines = [(m["head"] + m["type"].replace("``", "")) if (m := _PARAMETER_LINE.match(line)) else line
             for line in lines]
    text = "\n".join(lines)
    text = _MATH_ROLE.sub(lambda m: f"${m['tex']}$", text)
    return _ROLE.sub(lambda m: _role(m, module), text)


class RstToMarkdown(griffe.Extension):
    """Rewrites each docstring once its object is loaded (see the module docstring)."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is None:
            return
        module = obj.path if obj.is_module else obj.module.path
        obj.docstring.value = markdown_of(obj.docstring.value, module)
