"""The user manual: strict build, generated tables complete, exercise answers checked by hand.

The build runs in-process with MkDocs's own API and ``strict`` on, so a broken
link or anchor, a failing snippet or a failing worked example fails it.
Each exercise's stated answer is checked twice: against the block that
computes it with vdlab, and against an independent hand calculation below.
"""

from __future__ import annotations

import html as html_lib
import json
import math
import re
from pathlib import Path
from types import SimpleNamespace
from xml.etree import ElementTree

import pytest

mkdocs = pytest.importorskip("mkdocs", reason="the docs dependencies (mkdocs, mkdocs-material) are not installed")
pytest.importorskip("material", reason="mkdocs-material is not installed")
pytest.importorskip("mathjax", reason="django-static-mathjax (local MathJax) is not installed")
pytest.importorskip("mkdocstrings_handlers.python", reason="mkdocstrings-python is not installed")

import vdlab  # noqa: E402
from vdlab import docs_gen  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
G = 9.81  # the course's gravity


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    from mkdocs.commands.build import build
    from mkdocs.config import load_config

    out = tmp_path_factory.mktemp("site")
    config = load_config(str(ROOT / "mkdocs.yml"), site_dir=str(out), strict=True)
    build(config)  # raises mkdocs.exceptions.Abort on any warning in strict mode, PluginError on a failure
    return out


# ------------------------------------------------------------------ build

def test_site_builds_offline(site):
    for page in ("index.html", "getting-started.html", "vehicle-data.html", "channels.html", "maneuvers.html",
                 "models.html", "cli.html", "validation.html", "model/body.html", "theory/braking.html",
                 "exercises/tires.html", "bibliography.html", "api/vdlab.html", "api/analysis/braking.html"):
        assert (site / page).is_file(), page
    assert (site / "assets" / "mathjax" / "tex-svg-full.js").is_file()
    assert (site / "search" / "search_index.js").is_file()  # the offline plugin's search index
    body = (site / "model" / "body.html").read_text(encoding="utf-8")
    assert 'class="arithmatex"' in body and "assets/mathjax/tex-svg-full.js" in body
    assert 'href="../channels.html' in (site / "model" / "wheels.html").read_text(encoding="utf-8") \
        or "channels.html" in (site / "model" / "index.html").read_text(encoding="utf-8")


def test_example_pages_offer_their_notebooks(site):
    from vdlab import example_notebooks

    scripts = sorted(p for p in (DOCS / "examples").glob("*.py") if not p.name.startswith("_"))
    assert scripts
    for script in scripts:
        name = f"{script.stem}.ipynb"
        notebook = site / "examples" / name
        assert notebook.is_file(), name
        assert json.loads(notebook.read_text(encoding="utf-8")) == example_notebooks.notebook(script), name
        html = (site / "examples" / f"{script.stem}.html").read_text(encoding="utf-8")
        assert f'href="{name}"' in html and f'download="{name}"' in html, name
        for data in example_notebooks.data_files(script):  # what the notebook reads, beside it
            assert (site / "examples" / "data" / data.name).is_file() and f'href="data/{data.name}"' in html


def test_executed_snippet_output_is_in_the_page(site):
    html = (site / "getting-started.html").read_text(encoding="utf-8")
    car = vdlab.load_vehicle("compact_hatchback")
    assert f"static front axle load: {round(car.derived.static_axle_load_front)} N" in html


def test_built_parameter_page_lists_every_parameter(site):
    html = (site / "vehicle-data.html").read_text(encoding="utf-8")
    for section, _doc, params in docs_gen.parameter_groups():
        assert f'id="{section}"' in html, section
        start = html.index(f'id="{section}"')
        chunk = html[start:]
        for p in params:
            name = p.path.rsplit(".", 1)[1]
            assert f"<code>{name}</code>" in chunk, p.path


def test_built_channel_page_lists_every_channel(site):
    from vdlab.sim.channels import CHANNELS

    html = (site / "channels.html").read_text(encoding="utf-8")
    for c in CHANNELS:
        assert f"<code>{c.name}</code>" in html, c.name


def _text(html: str) -> str:
    """What a reader sees of an HTML fragment: tags dropped, entities decoded, white space collapsed."""
    return " ".join(html_lib.unescape(re.sub(r"<[^>]+>", " ", html)).split())


def _squashed(text: str) -> str:
    """``text`` without white space: what is compared between a source string and a page's text."""
    return "".join(text.split())


def _plain(text: str) -> str:
    """A help string or docstring line as the page shows it (code backticks dropped), white space dropped."""
    return _squashed(text.replace("`", ""))


# ------------------------------------------------------------------ API reference

def _api_pages(site) -> dict[str, str]:
    return {str(p.relative_to(site)): p.read_text(encoding="utf-8") for p in sorted((site / "api").rglob("*.html"))}


def _ids(html: str) -> set[str]:
    return set(re.findall(r'\sid="([^"]+)"', html))


def _heading(html: str, anchor: str) -> str:
    """The name the heading with the id ``anchor`` shows (its labels and permalink sign dropped)."""
    m = re.search(rf'<h\d id="{re.escape(anchor)}"[^>]*>(.*?)</h\d>', html, re.DOTALL)
    if not m:
        return ""
    inner = re.sub(r'<span class="doc doc-labels">.*?</span>|<a [^>]*class="headerlink".*?</a>', "", m.group(1),
                   flags=re.DOTALL)
    return _text(inner)


def test_api_reference_documents_every_public_name(site):
    import inspect

    pages = _api_pages(site)
    ids = set().union(*(_ids(h) for h in pages.values()))
    package_page = pages["api/vdlab.html"]
    shown = _squashed(_text(package_page))
    assert len(vdlab.__all__) >= 10
    for name in vdlab.__all__:
        obj = getattr(vdlab, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            where = f"{obj.__module__}.{obj.__qualname__}"
            doc = inspect.getdoc(obj).strip().splitlines()[0]
            assert _plain(doc)[:40] in shown, f"vdlab.{name}: its docstring is not shown"
        else:  # a value: documented where vdlab takes it from
            where = next((i for i in _ids(package_page) if i.endswith("." + name)), "")
        assert _heading(package_page, where) == f"vdlab.{name}", f"vdlab.{name}: no entry under its name"
    result = inspect.getdoc(__import__("vdlab.sim.result", fromlist=["Result"]).Result).splitlines()[0]
    assert "vdlab.sim.result.Result" in ids and _plain(result)[:40] in shown
    for name in __import__("vdlab.tires", fromlist=["__all__"]).__all__:
        assert f"vdlab.tires.{name}" in _ids(pages["api/tires.html"]), f"vdlab.tires.{name}"


def _calculators() -> list[tuple[str, str]]:
    """(module, function) for every public function of every module of vdlab.analysis (from the code)."""
    import importlib
    import inspect
    import pkgutil

    import vdlab.analysis as analysis

    out = []
    modules = [analysis] + [importlib.import_module(f"{analysis.__name__}.{m.name}")
                            for m in pkgutil.iter_modules(analysis.__path__) if not m.name.startswith("_")]
    for module in modules:
        names = getattr(module, "__all__", None) or [n for n in vars(module) if not n.startswith("_")]
        for name in names:
            obj = getattr(module, name)
            if inspect.isfunction(obj) and obj.__module__ == module.__name__:
                out.append((module.__name__, name))
    return out


def test_api_reference_documents_every_theory_calculator(site):
    pages = _api_pages(site)
    calculators = _calculators()
    assert len({m for m, _ in calculators}) >= 10 and len(calculators) > 80
    for module, name in calculators:
        page = "api/analysis/index.html" if module == "vdlab.analysis" else \
            f"api/analysis/{module.rsplit('.', 1)[1]}.html"
        assert page in pages, f"{module} has no page in the API reference ({page})"
        assert f"{module}.{name}" in _ids(pages[page]), f"{module}.{name} is not documented on {page}"
        assert _heading(pages[page], f"{module}.{name}") == name, f"{module}.{name} is not named on {page}"


def test_api_docstrings_render_as_markdown(site):
    pages = _api_pages(site)
    for page, html in pages.items():
        text = _text(html)
        assert ":func:`" not in text and ":class:`" not in text and ":mod:`" not in text, page
        assert ".. math::" not in text, page
    braking = pages["api/analysis/braking.html"]
    assert 'class="arithmatex"' in braking  # the module's .. math:: block is display math
    assert "<table>" in pages["api/analysis/index.html"]  # the package's module table


# ------------------------------------------------------------------ command line page

def _live_commands():
    """(path, command, context) for vdlab and every command below it, walked here from the Typer app."""
    import typer

    from vdlab import cli

    main = typer.main.get_command(cli.app)
    out = []

    def walk(cmd, ctx):
        out.append((ctx.command_path, cmd, ctx))
        for name, sub in getattr(cmd, "commands", {}).items():
            walk(sub, sub.context_class(sub, info_name=name, parent=ctx))

    walk(main, main.context_class(main, info_name="vdlab"))
    return out


def _cli_sections(html: str) -> dict[str, str]:
    heads = list(re.finditer(r'<h[23] id="(vdlab[\w-]*)"', html))
    return {m.group(1): html[m.start(): heads[k + 1].start() if k + 1 < len(heads) else len(html)]
            for k, m in enumerate(heads)}


def test_cli_page_shows_every_command_and_option_help(site):
    html = (site / "cli.html").read_text(encoding="utf-8")
    sections = _cli_sections(html)
    commands = _live_commands()
    assert len(commands) > 20
    subcommands = [path for path, _c, _x in commands if path.count(" ") == 2]
    assert "vdlab assignment make" in subcommands and "vdlab tire show" in subcommands
    options = 0
    for path, cmd, ctx in commands:
        anchor = path.replace(" ", "-")
        assert anchor in sections, f"{path}: no section on cli.html"
        text = _squashed(_text(sections[anchor]))
        usage = _squashed(cmd.get_usage(ctx).removeprefix("Usage:"))
        assert usage in text, f"{path}: usage line {usage!r} missing"
        for paragraph in re.split(r"\n\s*\n", cmd.help or ""):
            assert _plain(paragraph) in text, f"{path}: help text {paragraph[:60]!r} missing"
        for param in cmd.params:
            if getattr(param, "hidden", False):
                continue
            options += 1
            assert param.opts[0] in text, f"{path}: {param.opts[0]} missing"
            assert _plain(param.help or "") in text, f"{path} {param.opts[0]}: help {param.help!r} missing"
            if param.param_type_name == "option" and param.show_default and param.default not in (None, False, [],
                                                                                                  ()):
                record = param.get_help_record(ctx)[1]
                shown = re.search(r"\[default: ([^;\]]+)", record)
                if shown:
                    assert _squashed(f"default: {shown.group(1)}") in text, f"{path} {param.opts[0]}: default"
    assert options > 60


# ------------------------------------------------------------------ bibliography

def _bibliography_links(html: str) -> list[str]:
    return re.findall(r'href="(?:\.\./)*bibliography\.html#([^"]+)"', html)


def test_theory_and_model_pages_cite_the_bibliography(site):
    entries = _ids((site / "bibliography.html").read_text(encoding="utf-8"))
    for key in ("gillespie-1992", "wong-2008", "pacejka-2012", "milliken-1995", "dugoff-1970", "bosch-handbook",
                "aparicio-2009", "iso-8855", "iso-4138", "iso-8608", "iso-2631-1", "un-r13-h", "fmvss-126"):
        assert key in entries, key
    theory = sorted((DOCS / "theory").glob("*.md"))
    assert len(theory) >= 7
    for page in theory:
        html = (site / "theory" / page.with_suffix(".html").name).read_text(encoding="utf-8")
        assert _bibliography_links(html), f"theory/{page.name} cites no bibliography entry"
    cited = 0
    for page in sorted(site.rglob("*.html")):
        for anchor in _bibliography_links(page.read_text(encoding="utf-8")):
            cited += 1
            assert anchor in entries, f"{page.relative_to(site)} links bibliography.html#{anchor}, which is not there"
    assert cited >= 40


# ------------------------------------------------------------------ generated tables

def _sections(markdown: str) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    current = None
    for line in markdown.splitlines():
        m = re.match(r"#+ .*\{#([\w.-]+)\}", line)
        if m:
            current = m.group(1)
            out.setdefault(current, set())
            continue
        m = re.match(r"\| `(\w+)` \|", line)
        if m and current is not None:
            out[current].add(m.group(1))
    return out


def test_parameter_tables_list_every_declared_parameter():
    from vdlab.params import iter_parameters

    sections = _sections(docs_gen.parameter_tables())
    declared = list(iter_parameters())
    assert len(declared) > 100
    for p in declared:
        section, name = p.path.rsplit(".", 1)
        assert name in sections.get(section, set()), p.path
    assert sum(len(v) for v in sections.values()) == len(declared)


def test_channel_tables_list_every_channel_once():
    from vdlab.sim.channels import CHANNELS

    text = docs_gen.channel_tables()
    rows = re.findall(r"^\| `(\w+)` \|", text, re.MULTILINE)
    assert sorted(rows) == sorted(c.name for c in CHANNELS)
    for c in CHANNELS:
        assert re.search(rf"^\| `{c.name}` \| [^|]* \| {c.group} \| .* \| {c.stage} \|$", text, re.MULTILINE), c.name


def test_maneuver_page_lists_the_catalogue():
    import vdlab.maneuvers as m

    text = docs_gen.maneuver_pages()
    for name in m.list():
        assert f"{{#{name}}}" in text, name


def test_maneuver_page_shows_every_declared_value_and_metric():
    from vdlab.maneuvers import describe

    text = docs_gen.maneuver_pages()
    standard = [e for e in describe() if e.kind == "standard"]
    assert len(standard) >= 21
    for e in standard:
        section = text[text.index(f"{{#{e.name}}}"):]
        nxt = section.find("\n### ", 1)
        section = section[:nxt if nxt > 0 else None]
        assert e.standard in section, e.name
        for v in e.values:
            row = next((line for line in section.splitlines() if line.startswith(f"| `{v.name}` |")), None)
            assert row is not None, (e.name, v.name)
            assert f"`--{v.name.replace('_', '-')}`" in row and f"[{v.status}]" in row, (e.name, v.name)
        for metric in e.metrics:
            assert f"| `{metric.name}` |" in section, (e.name, metric.name)
        if any(v.status == "R" for v in e.values):
            assert "Defaults pending the standard text" in section, e.name


def test_model_and_sweep_tables():
    from vdlab.sim.ladder import MODELS
    from vdlab.sim.sweep import METRICS

    models = docs_gen.model_table()
    for name in MODELS:
        assert f"| `{name}` |" in models
    metrics = docs_gen.sweep_metric_table()
    for name in METRICS:
        assert f"| `{name}` |" in metrics


def test_cli_reference_lists_the_mounted_commands():
    text = docs_gen.cli_reference()
    for cmd in ("vdlab vehicles", "vdlab show", "vdlab check", "vdlab new", "vdlab run", "vdlab app",
                "vdlab sweep", "vdlab compare", "vdlab maneuvers show", "vdlab tire show", "vdlab tire plot",
                "vdlab theory braking", "vdlab theory performance"):
        assert f"`{cmd}" in text, cmd
    assert "not yet mounted" not in text


# ------------------------------------------------------------------ hook failures

def _page(uri="test.md"):
    return SimpleNamespace(file=SimpleNamespace(src_uri=uri))


def _hooks():
    import importlib.util

    spec = importlib.util.spec_from_file_location("vdlab_docs_hooks", DOCS / "hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_failing_snippet_fails_the_build():
    from mkdocs.exceptions import PluginError

    hooks = _hooks()
    ok = hooks.on_page_markdown("```python exec\nprint(6 * 7)\n```\n", _page(), None, None)
    assert "42" in ok
    with pytest.raises(PluginError, match="ZeroDivisionError"):
        hooks.on_page_markdown("text\n\n```python exec\n1 / 0\n```\n", _page(), None, None)


def test_a_wrong_stated_answer_fails_the_build():
    from mkdocs.exceptions import PluginError

    hooks = _hooks()
    page = '**Answer (x-1): 3.0**\n\n```python exercise id="x-1"\nanswer = 2.0\n```\n'
    with pytest.raises(PluginError, match="states"):
        hooks.on_page_markdown(page, _page(), None, None)
    with pytest.raises(PluginError, match="unknown directive"):
        hooks.on_page_markdown("<!-- vdlab:nonsense -->", _page(), None, None)


# ------------------------------------------------------------------ exercises

def _hand_tires_1():
    # Dugoff, free rolling: S = Ca tan(a), lambda = mu Fz / (2 S), Fy = -Ca tan(a) (2 - lambda) lambda
    ca, mu, fz, alpha = 60e3, 0.9, 4000.0, math.radians(4.0)
    s = ca * math.tan(alpha)
    lam = mu * fz / (2 * s)
    f = (2 - lam) * lam if lam < 1 else 1.0
    return -s * f


def _hand_aero_1():
    # P = 1/2 rho Cx Af v^3 with the compact hatchback's values
    rho, cx, af, v = 1.225, 0.275, 2.2, 130 / 3.6
    return 0.5 * rho * cx * af * v ** 3 / 1e3


def _hand_performance_1():
    m, f0, fv, rho, cx, af, v = 1380.0, 0.010, 6.5e-6, 1.225, 0.275, 2.2, 120 / 3.6
    resistance = m * G * (f0 + fv * v * v) + 0.5 * rho * cx * af * v * v
    return resistance * v / 1e3


def _hand_braking_1():
    l2, h, wheelbase, z = 1.608, 0.55, 2.636, 0.8
    return (l2 + h * z) / wheelbase


def _hand_lateral_1():
    r, mu, b = 100.0, 0.8, math.radians(5.0)
    return math.sqrt(G * r * (mu + math.tan(b)) / (1 - mu * math.tan(b))) * 3.6


def _hand_vertical_1():
    m, l2, wheelbase, mu, k, kt = 1380.0, 1.608, 2.636, 40.0, 25e3, 220e3
    ms = m * l2 / (2 * wheelbase) - mu
    a, b, c = ms * mu, ms * (k + kt) + mu * k, k * kt
    w2 = (b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    return math.sqrt(w2) / (2 * math.pi)


def _dugoff_fy(fz, ca=60e3, mu=0.9, alpha=math.radians(4.0)):
    s = ca * math.tan(alpha)
    lam = mu * fz / (2 * s)
    return -s * ((2 - lam) * lam if lam < 1 else 1.0)


def _hand_tires_3():
    return _dugoff_fy(5000.0) / _dugoff_fy(4000.0)


# the compact hatchback's data, as its file gives them
M, F0, FV, RHO, CX, AF, L1, L2, WB = 1380.0, 0.010, 6.5e-6, 1.225, 0.275, 2.2, 1.028, 1.608, 2.636
R0, KZ = 0.316, 220e3
FZ_FRONT, FZ_REAR = M * G * L2 / WB / 2, M * G * L1 / WB / 2
RE_FRONT, RE_REAR = R0 - FZ_FRONT / (3 * KZ), R0 - FZ_REAR / (3 * KZ)  # effective rolling radius at the load
SPIN = 2 * 0.95 + 2 * 0.85 + 0.05  # wheels and half-shafts [kg m^2]
M_EQ_OPEN = M + SPIN / RE_FRONT ** 2  # clutch open (the calculators reduce the spin at the driven radius)


def _road_load(v, cx=CX, af=AF):
    return M * G * (F0 + FV * v * v) + 0.5 * RHO * cx * af * v * v


def _hand_aero_2():
    from scipy.integrate import quad

    return quad(lambda v: M_EQ_OPEN / _road_load(v), 80 / 3.6, 120 / 3.6)[0]


def _hand_aero_4():
    # F_y = q A_f C_S' sin(beta) at the gust's peak: beta = atan(W/V), q = 1/2 rho (V^2 + W^2)
    v, w = 100 / 3.6, 15.0
    return 0.5 * 1.225 * (v * v + w * w) * 2.2 * 2.5 * math.sin(math.atan2(w, v))


def _hand_aero_3():
    v = 130 / 3.6
    return (_road_load(v, cx=0.25) / _road_load(v) - 1) * 100


TORQUE_SPEED = [1000, 1500, 2000, 3000, 3500, 4000, 5000, 6000, 6500]  # rpm
TORQUE = [165.0, 250.0, 250.0, 250.0, 250.0, 240.0, 210.0, 175.0, 150.0]
GEARS, FINAL, ETA = [3.62, 2.12, 1.36, 1.03, 0.84, 0.69], 3.94, [0.92, 0.93, 0.94, 0.95, 0.95, 0.95]


def _tractive(k, v):
    from scipy.interpolate import PchipInterpolator  # the monotone cubic through the table (Fritsch-Carlson)

    i = GEARS[k - 1] * FINAL
    torque = PchipInterpolator([w * math.pi / 30 for w in TORQUE_SPEED], TORQUE)
    return float(torque(v * i / RE_FRONT)) * i * ETA[k - 1] / RE_FRONT


def _hand_performance_2():
    v, i = 80 / 3.6, GEARS[2] * FINAL
    delta = 1 + (SPIN + (0.18 + 0.02) * i * i * ETA[2]) / (M * RE_FRONT ** 2)
    return (_tractive(3, v) - _road_load(v)) / (delta * M)


def _hand_performance_3():
    from scipy.optimize import brentq

    def top(af):
        best = 0.0
        for k in range(1, 7):
            i = GEARS[k - 1] * FINAL
            lo, hi = 1000 * math.pi / 30 * RE_FRONT / i, 6500 * math.pi / 30 * RE_FRONT / i
            gap = lambda v: _tractive(k, v) - _road_load(v, af=af)  # noqa: E731
            if gap(hi) > 0:
                best = max(best, hi)
            elif gap(lo) > 0:
                best = max(best, brentq(gap, lo, hi))
        return best

    return (top(2.42) / top(2.2) - 1) * 100


def _hand_braking_2():
    v = 80 / 3.6
    brakes = 0.25 * 4000 / RE_FRONT + 0.25 * 1760 / RE_REAR  # below the valve's knee: a quarter of each torque
    return -(brakes + _road_load(v)) / M_EQ_OPEN


def _hand_braking_3():
    return 0.055 * 0.8 / WB * 100


def _hand_lateral_2():
    v, steering_ratio, understeer = 80 / 3.6, 14.5, 0.0043523  # U measured by the constant-radius test
    return v / (steering_ratio * (WB + understeer * v * v))


def _hand_fitting_1():
    # F2 = m g f_v + 1/2 rho Cx Af, the compact hatchback's values (as performance-1)
    return M * G * 6.5e-6 + 0.5 * 1.225 * 0.275 * 2.2


def _hand_fitting_2():
    # the steady-state understeer gradient of the car's theory at the middle of the fitted a_y range [deg/g]
    import vdlab
    from vdlab.analysis.understeer import TERMS, understeer_breakdown

    car = vdlab.load_vehicle("compact_hatchback")
    return math.degrees(understeer_breakdown(car, TERMS, speed=60 / 3.6, lateral_acceleration=1.25).gradient) * G


def _hand_lateral_3():
    return (math.sqrt(0.9 / 0.8) - 1) * 100


def _hand_lateral_4():
    v, delta = 80 / 3.6, math.radians(90.0) / 14.8
    return min(v * delta / (2.825 + 0.002319 * v * v), 0.9 * 9.81 / v)  # single-track r, limited to mu g / v


def _front_body_frequency(k, m=M, mu=40.0, kt=KZ):
    ms = m * L2 / (2 * WB) - mu
    a, b, c = ms * mu, ms * (k + kt) + mu * k, k * kt
    return math.sqrt((b - math.sqrt(b * b - 4 * a * c)) / (2 * a)) / (2 * math.pi)


def _hand_vertical_2():
    # the quarter-car estimate: f = sqrt(k_ride / m_s) / 2 pi, the spring and the tire in series
    ms, k = M * L2 / (2 * WB) - 40.0, 25e3
    return math.sqrt(k * KZ / (k + KZ) / ms) / (2 * math.pi)


def _hand_vertical_3():
    return (_front_body_frequency(30e3) / _front_body_frequency(25e3) - 1) * 100


def _hand_traction_2():
    # the front axle's adhesion limit on mu = 0.3 less the rolling resistance, over the first gear's mass factor
    import vdlab
    from vdlab.analysis import performance

    car = vdlab.load_vehicle("compact_hatchback")
    m = car.data.general.mass
    return (performance.adhesion_limit(car, 0.3) - car.data.resistances.rolling_resistance_f0 * m * G) \
        / (m * performance.rotating_mass_factor(car, 1))


def _hand_electric_1():
    # the compact_electric at 100 km/h: road load, motor torque and speed through the reduction, its losses
    # k_c T² + k_i ω + k_w ω³, range E v / P_e
    v, r, i, eta = 100 / 3.6, 0.34052, 11.53, 0.97
    road = 1794 * 9.81 * (0.009 + 6.5e-6 * v * v) + 0.5 * 1.225 * 0.267 * 2.36 * v * v
    t, w = road * r / (i * eta), v * i / r
    return 58 * 3.6e6 * v / (t * w + 0.073 * t * t + 1.0 * w + 4e-7 * w ** 3) / 1e3


def _hand_electric_2():
    # a stop from 80 km/h at 0.3 pedal: uniform deceleration, the rear request regenerated, less the motor's and
    # the battery's losses (exercises/electric.md)
    v0, r, i, eta, m = 80 / 3.6, 0.34052, 11.53, 0.97, 1794.0
    front, rear = 0.3 * 5700, 0.3 * 3800
    m_eq = m + (4 * 1.15 + i * i * 0.04) / r ** 2
    s = 0.5 * m_eq * v0 ** 2 / ((front + rear) / r + 0.009 * m * 9.81 + 0.25 * 1.225 * 0.267 * 2.36 * v0 ** 2)
    duration, w0, torque = 2 * s / v0, v0 * i / r, eta * rear / i
    motor = 0.073 * torque ** 2 * duration + 1.0 * i * s / r + 4e-7 * w0 ** 3 * duration / 4
    current = torque * w0 / (310 + 0.9 * 90)  # the charging current at the start, falling linearly to zero
    return (eta * rear * s / r - motor - 0.06 * current ** 2 * duration / 3) / 1e3


HAND = {"tires-1": _hand_tires_1, "aero-1": _hand_aero_1, "performance-1": _hand_performance_1,
        "braking-1": _hand_braking_1, "lateral-1": _hand_lateral_1, "vertical-1": _hand_vertical_1,
        "tires-3": _hand_tires_3, "aero-3": _hand_aero_3, "performance-3": _hand_performance_3,
        "braking-3": _hand_braking_3, "lateral-3": _hand_lateral_3, "vertical-3": _hand_vertical_3,
        "fitting-3": lambda: 0.9 * 1.1632,  # the tested tire's PDX1: the sample file's, 10 % lower
        "lateral-4": _hand_lateral_4}
def _hand_controls_1():
    # ABS at the tire's peak on a road of k = 0.5: s = v²/(2 k μ_x g) + v t_apply/2 (pedal ramp of 0.15 s)
    from vdlab import tires
    from vdlab.analysis.tire_theory import vehicle_tire

    car = vdlab.load_vehicle("compact_hatchback")
    mu = float(tires.characteristics(vehicle_tire(car, "fl"), [FZ_FRONT]).mu_x[0])
    v = 100 / 3.6
    return v * v / (2 * 0.5 * mu * G) + v * 0.15 / 2


def _hand_controls_2():
    # locked brakes on split μ: M = (k_H − k_L) μ_s m g/2 · t/2, μ_s of the tire at κ = −1 and 12.5 m/s
    from vdlab import tires
    from vdlab.analysis.tire_theory import vehicle_tire

    car = vdlab.load_vehicle("compact_hatchback")
    mu_s = -float(tires.evaluate(vehicle_tire(car, "fl"), FZ_FRONT, -1.0, 0.0, vx=12.5).fx) / FZ_FRONT
    return (1.0 - 0.3) * mu_s * M * G / 2 * (1.549 + 1.520) / 4


HAND["controls-3"] = lambda: 0.9 * G / (80 / 3.6)  # the ESC reference's cap μ g/v at 80 km/h
HAND["traction-1"] = lambda: 0.2 * 4000 * 0.31 * (1 + 2.5)  # T_low (1 + TBR), the torque bias ratio
HAND["electric-1"] = _hand_electric_1
# exercises that need the simulation: the stated answer is the model's; the hand calculation is the theory the
# text compares it with, within the tolerance the text explains
SIMULATED = {
    "tires-2": (lambda: L2 / WB, 0.03),  # aligning moments and the steered wheels: +2.1 %
    "aero-2": (_hand_aero_2, 0.002),  # each wheel's own radius and its slip: 0.02 %
    "aero-4": (_hand_aero_4, 0.03),  # the car drifts with the gust and its speed sags: -1.2 %
    "performance-2": (_hand_performance_2, 0.015),  # drive slip and pitch: -0.7 %
    "braking-2": (_hand_braking_2, 0.005),  # the front radius under the load transfer: +0.1 %
    "lateral-2": (_hand_lateral_2, 0.03),  # U grows with a_y; the mean U of the circle: +1.4 %
    # the sprung mass's pitch coupling (dynamic index 0.86: +2.3 %) and the damper (|lambda| of the damped
    # mode: +1.7 %), the camber curve's thrust through the jacking (+0.5 %), less the piecewise damper: +4.1 %
    "vertical-2": (_hand_vertical_2, 0.045),
    "fitting-1": (_hand_fitting_1, 0.001),  # each wheel's own loaded radius and its slip: +0.02 %
    "fitting-2": (_hand_fitting_2, 0.01),  # K changes with a_y across the fitted 0.5-2 m/s^2: -0.7 %
    "controls-1": (_hand_controls_1, 0.04),  # rear tires' higher peak and drag, less the ABS cycling: -1.6 %
    "controls-2": (_hand_controls_2, 0.10),  # load moves to the low-μ side as the car yaws and slides: -8 %
    "traction-2": (_hand_traction_2, 0.08),  # the controlled slip's spread about the tire's peak: -7.3 %
    "electric-2": (_hand_electric_2, 0.03),  # the deceleration's build-up and fade-out, the mean drag: -1.8 %
    # (t_p + n) m l_r / (L i_s): the side force along the steered wheels as the car coasts, the trails under the
    # load transfer: +0.6 %
    "lateral-5": (lambda: (0.032 + 0.020) * 1380 * (2.636 - 1.028) / (2.636 * 14.5), 0.04),
}
UNITS = ("tires", "aerodynamics", "performance", "braking", "lateral", "vertical")


def _all_exercises():
    out = []
    for page in sorted((DOCS / "exercises").glob("*.md")):
        out.extend(docs_gen.exercise_blocks(page.read_text(encoding="utf-8"), page=str(page.relative_to(ROOT))))
    return out


def test_every_unit_has_an_exercise_with_a_checked_answer():
    for unit in UNITS:
        blocks = docs_gen.exercise_blocks((DOCS / "exercises" / f"{unit}.md").read_text(encoding="utf-8"), unit)
        assert blocks, f"no exercise for the {unit} unit"
    ids = [e.id for e in _all_exercises()]
    assert len(ids) == len(set(ids)), "exercise ids must be unique"
    missing = set(ids) - set(HAND) - set(SIMULATED)
    assert not missing, f"exercises without a hand calculation in this test: {sorted(missing)}"


@pytest.mark.parametrize("exercise", _all_exercises(), ids=lambda e: e.id)
def test_exercise_answer(exercise):
    computed = exercise.compute()
    assert computed == pytest.approx(exercise.stated, rel=exercise.rel), "the block disagrees with the text"
    if exercise.id in SIMULATED:
        theory, tolerance = SIMULATED[exercise.id]
        assert exercise.stated == pytest.approx(theory(), rel=tolerance), "the simulation departs from the theory"
        return
    # the stated answer is rounded to about 6 digits: allow that much against the hand calculation
    assert exercise.stated == pytest.approx(HAND[exercise.id](), rel=max(exercise.rel, 1e-5)), \
        "the stated answer disagrees with the hand calculation"


# ------------------------------------------------------------------ validation log

def test_validation_recorder_and_table(tmp_path, monkeypatch):
    log = tmp_path / "validation.json"
    monkeypatch.setenv(docs_gen.VALIDATION_ENV, str(log))
    assert "Not yet recorded" in docs_gen.validation_table()
    docs_gen.record_validation("coast-down", "time to 50 km/h", 20.0, 20.3, 0.02, "RK4 at 1 ms", unit="s",
                               relative=True)
    docs_gen.record_validation("coast-down", "time to 50 km/h", 20.0, 20.1, 0.02, "RK4 at 1 ms", unit="s",
                               relative=True)  # a rerun replaces the record
    docs_gen.record_validation("static loads", "front axle load", 8258.0, 8300.0, 10.0, "static equilibrium",
                               unit="N")
    records = docs_gen.read_validation()
    assert len(records) == 2
    first = next(r for r in records if r["case"] == "coast-down")
    assert first["measured"] == 20.1 and first["passed"] and first["error"] == pytest.approx(0.005)
    table = docs_gen.validation_table()
    assert "2 cases" in table and "**FAIL**" in table and "pass" in table and "0.5 %" in table


def test_built_validation_page_shows_the_log(site):
    html = (site / "validation.html").read_text(encoding="utf-8")
    records = docs_gen.read_validation()
    if not records:
        assert "Not yet recorded" in html
        return
    assert f"{len(records)} cases" in html
    for r in records:
        assert html_lib.escape(docs_gen.md_escape(r["quantity"]), quote=False) in html, r["quantity"]


def test_leave_one_out_table_marks_misses_with_their_reason():
    from vdlab.estimation.leave_one_out import MISSES, Row

    miss = MISSES[("light_van", "front axle load")]
    rows = [Row("light_van", "front axle load", "N", 9372.0, 11670.0, miss),
            Row("suv", "top speed", "km/h", 207.2, 212.3, None),
            Row("suv", "roll gradient", "deg/g", 6.0, 7.0, None),  # +16.7 %: outside the 10 % goal
            Row("suv", "understeer gradient", "deg/g", 0.28, 0.47, None)]  # +68 % but 0.19 deg/g: the floor
    table = docs_gen.leave_one_out_table(rows)
    lines = {line.split(" | ")[0].lstrip("| ") + "/" + line.split(" | ")[1]: line for line in table.splitlines()
             if line.startswith("| ") and " | " in line}
    assert "9372 N" in lines["light_van/front axle load"] and "11670 N" in lines["light_van/front axle load"]
    assert "+24.5 %" in lines["light_van/front axle load"] and f"known miss: {miss.reason}" in \
        lines["light_van/front axle load"]
    assert "+2.5 %" in lines["suv/top speed"] and lines["suv/top speed"].endswith("| within goal |")
    assert "**outside goal**" in lines["suv/roll gradient"]
    assert "within goal (0.19 deg/g ≤ 0.25)" in lines["suv/understeer gradient"]
    assert table.startswith("2 library cars")


def test_built_validation_page_shows_the_leave_one_out_table(site):
    from vdlab.estimation.leave_one_out import MISSES

    html = (site / "validation.html").read_text(encoding="utf-8")
    assert "leave one out" in html.lower()
    for (car, output), miss in MISSES.items():
        assert html_lib.escape(f"known miss: {miss.reason}", quote=False) in html, (car, output)


def test_pages_say_nothing_stale():
    stale = ("not yet mounted", "not yet re-exported", "does not call them yet", "is still the flat level road",
             "Open loop only", "neither `vdlab app`", "until the kernel above is wired in")
    for page in sorted(DOCS.rglob("*.md")):
        text = page.read_text(encoding="utf-8")
        for phrase in stale:
            assert phrase not in text, f"{page.relative_to(ROOT)}: {phrase!r}"


# ------------------------------------------------------------------ failures that must stop the build

def test_a_broken_link_fails_the_strict_build(tmp_path):
    from mkdocs.commands.build import build
    from mkdocs.config import load_config
    from mkdocs.exceptions import Abort

    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text("# Home\n\nSee [a page that does not exist](missing.md).\n", encoding="utf-8")
    config = load_config(str(ROOT / "mkdocs.yml"), docs_dir=str(docs), site_dir=str(tmp_path / "site"),
                         nav=[{"Home": "index.md"}], strict=True)
    with pytest.raises(Abort):
        build(config)


def test_a_missing_bibliography_anchor_fails_the_strict_build(tmp_path, monkeypatch):
    from mkdocs.commands.build import build
    from mkdocs.config import load_config
    from mkdocs.exceptions import Abort

    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "bibliography.md").write_text("# Bibliography\n\n**[Wong 2008]** Theory of Ground Vehicles.\n"
                                          "{#wong-2008}\n", encoding="utf-8")

    def build_citing(anchor):
        (docs / "index.md").write_text(f"# Home\n\nAs [Wong](bibliography.md#{anchor}) shows.\n", encoding="utf-8")
        config = load_config(str(ROOT / "mkdocs.yml"), docs_dir=str(docs), site_dir=str(tmp_path / "site"),
                             nav=[{"Home": "index.md"}, {"Bibliography": "bibliography.md"}], strict=True)
        # no worked examples here: their pages link theory pages this small site does not have
        monkeypatch.setattr(config.plugins["docs/hooks.py"], "_example_scripts", list)
        build(config)

    build_citing("wong-2008")  # the entry's anchor: builds
    with pytest.raises(Abort):
        build_citing("wong-2009")  # an anchor no entry has


def test_every_png_figure_has_an_svg_twin(site):
    pngs = sorted(p for p in site.rglob("*.png") if "assets" not in p.relative_to(site).parts)
    scripts = sorted(p for p in (DOCS / "examples").glob("*.py") if not p.name.startswith("_"))
    assert len(pngs) >= len(scripts)
    for png in pngs:
        svg = png.with_suffix(".svg")
        assert svg.is_file(), f"{png.relative_to(site)} has no SVG beside it"
        assert ElementTree.parse(svg).getroot().tag == "{http://www.w3.org/2000/svg}svg", svg
    for page in sorted(site.rglob("*.html")):
        html = page.read_text(encoding="utf-8")
        for src in re.findall(r'<img[^>]* src="([^"]+\.png)"', html):
            assert f'href="{src[:-4]}.svg"' in html, f"{page.relative_to(site)}: {src} without its SVG link"


def test_a_failing_example_fails_and_a_good_one_is_embedded(tmp_path, monkeypatch):
    from mkdocs.exceptions import PluginError

    hooks = _hooks()
    monkeypatch.setattr(hooks, "CACHE", tmp_path / "cache")
    good = tmp_path / "good.py"
    good.write_text('"""A good example.\n\nIt prints and saves a figure."""\nimport matplotlib.pyplot as plt\n'
                    'print("hello from the example")\nplt.plot([0, 1])\nplt.savefig("figure.png")\n',
                    encoding="utf-8")
    run = hooks._run_example(good, "digest")
    assert "hello from the example" in run["output"]
    assert [f.name for f in run["figures"]] == ["figure.png", "figure.svg"]  # the launcher saved the SVG twin
    assert ElementTree.parse(run["figures"][1]).getroot().tag == "{http://www.w3.org/2000/svg}svg"
    page = hooks._example_page(good, run)
    assert page.startswith("# A good example") and "![figure.png](good/figure.png)" in page
    assert "[SVG](good/figure.svg" in page and "![figure.svg]" not in page  # a link under the PNG, not a 2nd image
    assert "[good.ipynb](good.ipynb)" in page  # its notebook, offered for download
    assert hooks._run_example(good, "digest")["output"] == run["output"]  # cached
    bad = tmp_path / "bad.py"
    bad.write_text("raise RuntimeError('this example is broken')\n", encoding="utf-8")
    with pytest.raises(PluginError, match="this example is broken"):
        hooks._run_example(bad, "digest")


# ------------------------------------------------------------------ theory figures

THEORY_UNITS = ("tires", "resistances", "performance", "braking", "lateral", "vertical")


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")  # the IHDR chunk


def test_every_theory_page_shows_its_figures_for_the_default_vehicle(site):
    from vdlab import docs_figures

    vehicle = vdlab.load_vehicle(vdlab.DEFAULT_VEHICLE)
    placed = []
    for unit in THEORY_UNITS:
        page = site / "theory" / f"{unit}.html"
        figures = re.findall(r"<figure[^>]*>(.*?)</figure>", page.read_text(encoding="utf-8"), re.DOTALL)
        assert figures, f"theory/{unit}.html has no figure"
        for fig in figures:
            src = re.search(r'<img[^>]* src="([^"]+\.png)"', fig).group(1)
            png, svg = page.parent / src, (page.parent / src).with_suffix(".svg")
            assert f'href="{src[:-4]}.svg"' in fig, f"theory/{unit}.html: {src} without the link to its SVG"
            root = ElementTree.parse(svg).getroot()
            assert root.tag == "{http://www.w3.org/2000/svg}svg", svg
            width, height = _png_size(png)  # the same figure: the SVG has the PNG's aspect ratio
            assert float(root.get("width").removesuffix("pt")) / float(root.get("height").removesuffix("pt")) \
                == pytest.approx(width / height, rel=0.01), src
            caption = _text(re.search(r"<figcaption>(.*?)</figcaption>", fig, re.DOTALL).group(1))
            assert f"the {vehicle.data.info.vehicle_class} {vehicle.name}" in caption, caption
            placed.append(png.stem)
    assert sorted(placed) == sorted(docs_figures.FIGURES), "each declared figure is on a theory page, once"


def test_theory_figures_are_drawn_once_per_tree(tmp_path, monkeypatch):
    from vdlab import docs_figures
    from vdlab.plots import diagrams

    drawn = []
    real = diagrams.road_loads
    monkeypatch.setattr(diagrams, "road_loads", lambda v: drawn.append(v.name) or real(v))
    first = docs_figures.drawn_figure("road_loads", tmp_path, "tree-1")
    svg = first.svg.read_bytes()
    assert docs_figures.drawn_figure("road_loads", tmp_path, "tree-1") == first
    assert drawn == [vdlab.DEFAULT_VEHICLE], "an unchanged tree draws the figure once"
    changed = docs_figures.drawn_figure("road_loads", tmp_path, "tree-2")
    assert len(drawn) == 2 and changed.png != first.png and not first.png.parent.exists()  # the stale entry goes
    assert changed.svg.read_bytes() == svg, "the same figure gives the same SVG (no date, fixed ids)"
    assert [p.name for p in tmp_path.iterdir()] == [changed.png.parent.name]


def test_an_unknown_theory_figure_fails_the_build():
    from mkdocs.exceptions import PluginError

    hooks = _hooks()
    with pytest.raises(PluginError, match=r"test\.md: .*unknown theory figure 'nonsense'; known: tire_curves"):
        hooks.on_page_markdown("text\n\n<!-- vdlab:figure nonsense -->\n", _page(), None, None)


def test_the_manual_draws_the_figures_of_vdlab_theory(tmp_path, monkeypatch):
    """Each figure of the manual is the one its `vdlab theory` command writes, from the same diagram function;
    every figure the command writes is in the manual."""
    from matplotlib.figure import Figure
    from typer.testing import CliRunner

    from vdlab import docs_figures
    from vdlab.cli.theory import theory_app
    from vdlab.plots import diagrams

    calls = []
    for name in diagrams.__all__:  # stand-ins: the command's numbers run, its figures are not drawn
        monkeypatch.setattr(diagrams, name, lambda *a, _name=name, **k: calls.append(_name) or Figure((1, 1)))
    for command in sorted({f.command for f in docs_figures.FIGURES.values()}):
        declared = [f for f in docs_figures.FIGURES.values() if f.command == command]
        calls.clear()
        out = tmp_path / command
        res = CliRunner().invoke(theory_app, [command, vdlab.DEFAULT_VEHICLE, "--out", str(out)])
        assert res.exit_code == 0, res.output
        assert sorted(p.stem for p in out.glob("*.png")) == sorted(f.name for f in declared), command
        assert sorted(calls) == sorted(f.draw for f in declared), command
