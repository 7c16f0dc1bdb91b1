"""Accessibility of the web app in Chromium: keyboard, focus, names for screen readers, dark scheme, narrow window.

Every screen registered in :data:`vdlab.app.main.SCREENS` is checked, so a screen added later is covered too:

* the keyboard walk: the skip link comes first and jumps to the screen; the screen tabs are one ARIA tablist
  (arrow keys, Home, End); Tab reaches every control of each screen, in document order, each with a visible
  focus ring;
* axe-core (bundled by ``axe-playwright-python``) on each screen: every rule in the light scheme, colour
  contrast in the dark scheme (``prefers-color-scheme: dark`` emulated), every rule but colour contrast at
  390 px; a "serious" or "critical" violation fails the test, and the counts per impact are printed;
* in the dark scheme the page and the Plotly figures are dark, with text at 4.5:1 or more;
* at 390 px nothing is wider than the window, and the tabs are a menu opened by a button.

One server and one page serve the module; each test sets the width and scheme it checks. The server uses the
stand-in simulator (nothing here runs a simulation). Screenshots go to
``out/screenshots/a11y_<mode>_<screen>.png``.
"""

from __future__ import annotations

import pytest

from browser import ARGS, CHROMIUM, SHOTS, sync_api

playwright_api = sync_api()
axe_base = pytest.importorskip("axe_playwright_python.base", reason="axe-playwright-python is not installed")

import app_process  # noqa: E402  (tests/app is on the path of its own tests)

from vdlab.app.main import SCREENS  # noqa: E402
WIDE, NARROW = 1400, 390
HEADER_STOPS = 4  # at most this many controls between the skip link and the screen tabs
FAILING_IMPACTS = ("serious", "critical")
KEYS = [key for key, _ in SCREENS]

# Colour contrast is checked on a sample of each generated list: the rows of one table or one form section share
# their styles, so the first rows stand for the rest (checking all ~1700 nodes of the help screen takes axe
# tens of seconds). Every other rule sees the whole page.
CONTRAST_SAMPLE_EXCLUDE = [
    ".help-table tbody tr:nth-child(n+4)", ".derived-table tbody tr:nth-child(n+4)",
    ".param-section > .param-row:nth-child(n+6)", ".dash-spreadsheet-inner tr:nth-child(n+4)",
]

# What takes the focus with Tab, in the page's order (the dropdown's own input is inert: its button is the stop).
FOCUSABLE = ("a[href], button:not([disabled]), input:not([disabled]):not([type=hidden]), select:not([disabled]), "
             "textarea:not([disabled]), summary, [tabindex]")
# a radio group is one tab stop (its checked button; the arrows move within it), as browsers do
TAB_STOPS_JS = """(root) => [...root.querySelectorAll(%r)].filter(e => e.tabIndex >= 0 && !e.inert &&
    !e.closest('[inert]') && e.getClientRects().length > 0 && getComputedStyle(e).visibility !== 'hidden' &&
    !(e.closest('details:not([open])') && e.tagName !== 'SUMMARY') &&
    !(e.type === 'radio' && !e.checked && e.name &&
      document.querySelector('input[type=radio][name="' + CSS.escape(e.name) + '"]:checked')))""" % FOCUSABLE

# WCAG relative luminance and contrast ratio of two CSS colours (rgb()/rgba() as computed styles give them).
CONTRAST_JS = """
window.vdlabContrast = (fg, bg) => {
  const rgb = c => (c.match(/[\\d.]+/g) || [0, 0, 0]).slice(0, 3).map(Number);
  const lum = c => { const [r, g, b] = rgb(c).map(v => { v /= 255;
      return v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4; });
    return 0.2126 * r + 0.7152 * g + 0.0722 * b; };
  const [a, b] = [lum(fg), lum(bg)].sort((x, y) => y - x);
  return (a + 0.05) / (b + 0.05);
};
"""


@pytest.fixture(scope="module")
def server():
    # the first page builds every screen's caches (several seconds, more on a loaded machine): a longer start
    proc, url = app_process.start("--stand-in", "--no-warm", poll=0.3, within=180.0)
    yield url + "/"
    app_process.stop(proc)


@pytest.fixture(scope="module")
def browser():
    SHOTS.mkdir(parents=True, exist_ok=True)
    with playwright_api.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        yield chromium
        chromium.close()


@pytest.fixture(scope="module")
def app_page(browser, server):
    """One page for the module: each test sets the width and colour scheme it checks (:func:`mode`)."""
    page = open_page(browser, server)
    yield page
    page.context.close()


@pytest.fixture
def wide(app_page):
    return mode(app_page)


def mode(page, width=WIDE, scheme="light"):
    """The page at ``width`` px in the ``scheme`` colour scheme (emulated ``prefers-color-scheme``)."""
    page.set_viewport_size({"width": width, "height": 900})
    page.emulate_media(color_scheme=scheme)
    page.wait_for_function("w => document.documentElement.clientWidth <= w", arg=width)
    return page


def open_page(browser, server):
    context = browser.new_context(viewport={"width": WIDE, "height": 900}, color_scheme="light")
    page = context.new_page()
    page.set_default_timeout(20_000)
    page.goto(server)
    page.wait_for_selector("#group-general .param-row", timeout=60_000)
    page.wait_for_selector("#screens[role=tablist] [role=tab][aria-selected=true]", state="attached")  # vdlab.js ran
    page.wait_for_selector("#vehicle-library.dash-dropdown[tabindex='0']")  # the dropdowns' code is loaded late
    page.add_script_tag(content=axe_base.AXE_SCRIPT)
    page.add_script_tag(content=CONTRAST_JS)
    return page


def show(page, key):
    """Bring screen ``key`` up as a user would: its tab, or at narrow widths the menu and then the tab."""
    if page.is_visible("#screens-menu"):
        page.click("#screens-menu")
        page.wait_for_selector("#screens", state="visible")
    page.click(f"#tab-{key}")
    page.wait_for_selector(f"#screen-{key}", state="visible")
    page.wait_for_selector(f"#tab-{key}[aria-selected=true]", state="attached")
    page.wait_for_function("!document.querySelector('#screen-panel [data-dash-is-loading=true]')", timeout=60_000)


def axe(page, rules: str) -> list[dict]:
    """The violations axe finds on the page: ``structure`` (every rule but colour contrast, the whole page) or
    ``contrast`` (colour contrast, on the sample of :data:`CONTRAST_SAMPLE_EXCLUDE`)."""
    if rules == "structure":
        context, options = "document", {"rules": {"color-contrast": {"enabled": False}}}
    else:
        context, options = {"exclude": CONTRAST_SAMPLE_EXCLUDE}, {"runOnly": ["color-contrast"]}
    options["resultTypes"] = ["violations"]
    return page.evaluate("([context, options]) => axe.run(context === 'document' ? document : context, options)"
                         ".then(r => r.violations.map(v => ({id: v.id, impact: v.impact, help: v.help, "
                         "nodes: v.nodes.map(n => n.target.join(' ') + ': ' + n.failureSummary)})))",
                         [context, options])


def check_axe(page, mode: str, runs: tuple[str, ...], each=None) -> None:
    """axe on every screen: a screenshot of each, the counts printed, a serious or critical violation fails.
    ``each(page, key)``, when given, checks more on each screen."""
    failing, counts = [], {}
    for key in KEYS:
        show(page, key)
        page.screenshot(path=str(SHOTS / f"a11y_{mode}_{key}.png"))
        if each is not None:
            each(page, key)
        found = [v for rules in runs for v in axe(page, rules)]
        counts[key] = {impact: sum(len(v["nodes"]) for v in found if v["impact"] == impact)
                       for impact in ("critical", "serious", "moderate", "minor")}
        failing += [f"{key}: {v['impact']} {v['id']} ({v['help']}): {v['nodes'][:3]}" for v in found
                    if v["impact"] in FAILING_IMPACTS]
        print(*(f"  {key}: {v['impact']} {v['id']}: {v['nodes'][:1]}" for v in found), sep="\n")
    print(f"\naxe ({mode}, {'+'.join(runs)}), nodes per impact:")
    for key, c in counts.items():
        print(f"  {key:12s} " + "  ".join(f"{impact} {n}" for impact, n in c.items()))
    assert not failing, "\n".join(failing)


def test_stylesheet_and_script_are_served_with_the_page(server):
    """Dash serves the package's assets folder and links its files into the page, which says its language."""
    import urllib.request

    with urllib.request.urlopen(server) as r:
        index = r.read().decode()
    assert '<html lang="en">' in index
    for name, kind in (("vdlab.css", "text/css"), ("vdlab.js", "javascript")):
        assert f"/assets/{name}" in index, name
        with urllib.request.urlopen(server + f"assets/{name}") as r:
            assert r.status == 200 and kind in r.headers["Content-Type"], (name, r.headers["Content-Type"])
            assert len(r.read()) > 1000


# -- keyboard -----------------------------------------------------------------------------------------------------

def focused(page) -> dict:
    return page.evaluate("""() => { const e = document.activeElement, s = getComputedStyle(e);
        return {id: e.id, role: e.getAttribute('role'), cls: e.className, text: e.innerText,
                ring: s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2,
                top: e.getBoundingClientRect().top}; }""")


# [ms the frame lasted, what had the focus] for each animation frame during ``ms`` milliseconds
FOCUS_FRAMES_JS = """ms => new Promise(done => { const frames = [], t0 = performance.now(); let last = t0;
    const tick = now => { const e = document.activeElement;
        frames.push([now - last, !e || e === document.body ? 'BODY' : e.id || e.tagName]); last = now;
        if (now - t0 < ms) requestAnimationFrame(tick); else done(frames); };
    requestAnimationFrame(tick); })"""


def test_skip_link_and_tabs_by_keyboard(wide):
    page = wide
    show(page, KEYS[0])
    page.focus(f"#tab-{KEYS[0]}")
    in_header = "document.activeElement && document.activeElement.closest('header') !== null"
    for _ in range(HEADER_STOPS + 1):  # back through the header's controls (session export and import)
        page.keyboard.press("Shift+Tab")
        if focused(page)["text"] == "Skip to content":
            break
        assert page.evaluate(in_header), focused(page)
    first = focused(page)
    assert first["text"] == "Skip to content" and first["ring"] and first["top"] >= 0, first
    page.keyboard.press("Shift+Tab")  # nothing comes before the skip link
    assert page.evaluate("document.activeElement === document.body || document.activeElement === null")
    page.keyboard.press("Tab")
    assert focused(page)["text"] == "Skip to content"
    for _ in range(HEADER_STOPS + 1):  # then the header's controls, then the selected screen tab
        page.keyboard.press("Tab")
        if focused(page)["id"] == "tab-vehicle":
            break
        assert page.evaluate(in_header), focused(page)
    stop = focused(page)  # the tablist is one tab stop
    assert stop["id"] == "tab-vehicle" and stop["role"] == "tab" and stop["ring"], stop
    assert page.locator("#screens [role=tab][tabindex='0']").count() == 1
    assert page.locator("#screens [role=tab]").count() == len(SCREENS)
    for key in KEYS[1:]:
        page.keyboard.press("ArrowRight")
        page.wait_for_selector(f"#screen-{key}", state="visible")
        now = focused(page)
        assert now["id"] == f"tab-{key}" and now["ring"], now
        assert page.get_attribute(f"#tab-{key}", "aria-selected") == "true"
        assert page.get_attribute("#screen-panel", "aria-labelledby") == f"tab-{key}"
    page.screenshot(path=str(SHOTS / "a11y_keyboard_tabs.png"))
    page.keyboard.press("ArrowRight")  # wraps round to the first screen
    page.wait_for_selector(f"#screen-{KEYS[0]}", state="visible")
    page.keyboard.press("End")
    page.wait_for_selector(f"#screen-{KEYS[-1]}", state="visible")
    page.keyboard.press("Home")
    page.wait_for_selector(f"#screen-{KEYS[0]}", state="visible")
    assert focused(page)["id"] == f"tab-{KEYS[0]}"
    page.keyboard.press("Tab")  # from the tabs into the screen
    assert page.evaluate("document.getElementById('screen-panel').contains(document.activeElement)")

    page.focus(".skip-link")
    page.keyboard.press("Enter")
    page.wait_for_function("document.activeElement && document.activeElement.id === 'screen-panel'")


def test_tab_reaches_every_control_in_order_with_visible_focus(wide):
    page = wide
    page.evaluate("""() => { window.vdlabFocusLog = [];
        document.addEventListener('focusin', ev => { const s = getComputedStyle(ev.target);
            window.vdlabFocusLog.push({el: ev.target,
                ring: s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2}); }); }""")
    problems, reached = [], {}
    for key in KEYS:
        show(page, key)
        stops = page.evaluate(f"() => ({TAB_STOPS_JS})(document.getElementById('screen-panel')).length")
        page.focus(f"#tab-{key}")
        page.evaluate("window.vdlabFocusLog = []")
        for _ in range(stops):
            page.keyboard.press("Tab")
        # what Tab reached, against the screen's focusable elements in document order
        report = page.evaluate(f"""() => {{
            const want = ({TAB_STOPS_JS})(document.getElementById('screen-panel'));
            const got = window.vdlabFocusLog.map(f => f.el);
            const name = e => e.tagName.toLowerCase() + (e.id ? '#' + e.id : '') +
                (e.className && typeof e.className === 'string' ? '.' + e.className.split(' ')[0] : '') +
                ' "' + (e.getAttribute('aria-label') || e.innerText || e.value || '').slice(0, 30) + '"';
            const firstDiff = want.findIndex((e, i) => got[i] !== e);
            return {{count: want.length, missed: want.filter(e => !got.includes(e)).map(name).slice(0, 5),
                     firstDiff, wanted: firstDiff >= 0 ? name(want[firstDiff]) : '',
                     got: firstDiff >= 0 && got[firstDiff] ? name(got[firstDiff]) : '',
                     noRing: window.vdlabFocusLog.filter(f => !f.ring).map(f => name(f.el)).slice(0, 5),
                     helpIcons: [...document.querySelectorAll('#screen-panel .help-icon')]
                         .filter(e => e.getClientRects().length > 0).length,
                     helpReached: got.filter(e => e.classList.contains('help-icon')).length}}; }}""")
        reached[key] = report["count"]
        if report["missed"] or report["firstDiff"] >= 0:
            problems.append(f"{key}: Tab missed {report['missed']}; at stop {report['firstDiff']} it reached "
                            f"{report['got']} instead of {report['wanted']}")
        if report["noRing"]:
            problems.append(f"{key}: no visible focus ring on {report['noRing']}")
        if report["helpReached"] != report["helpIcons"]:
            problems.append(f"{key}: {report['helpReached']} of {report['helpIcons']} help icons reached by Tab")
    print(f"\ntab stops per screen: {reached}")
    page.keyboard.press("Shift+Tab")
    page.screenshot(path=str(SHOTS / "a11y_keyboard_focus.png"))
    assert not problems, "\n".join(problems)


def test_dropdown_by_keyboard(wide):
    """A dropdown is one tab stop named by its label; Enter opens it, the arrows choose, Enter picks."""
    page = wide
    show(page, "vehicle")
    # the vehicle form may still be rendered again once after the screen shows (the execution screen's control
    # switches write the tab's vehicle back), which drops the focus to the body: start over until it holds
    for _attempt in range(20):
        page.focus("#tab-vehicle")
        page.keyboard.press("Tab")
        if focused(page)["text"].startswith("Help:"):  # the screen's help panel comes first
            page.keyboard.press("Tab")
        if focused(page)["id"] == "vehicle-library":
            break
        page.wait_for_timeout(250)
    assert focused(page)["id"] == "vehicle-library", focused(page)
    names = page.evaluate("""() => document.getElementById('vehicle-library').getAttribute('aria-labelledby')
        .split(' ').map(id => document.getElementById(id).textContent)""")
    assert names[0] == "Library vehicle", names
    page.keyboard.press("Enter")
    page.wait_for_selector("#vehicle-library[aria-expanded=true]")
    # the list's search field takes the focus once the list has opened (a key pressed before goes elsewhere)
    page.wait_for_function("document.activeElement.classList.contains('dash-dropdown-search')")
    page.keyboard.press("ArrowDown")
    page.wait_for_function("document.activeElement.classList.contains('dash-options-list-option-checkbox')")
    chosen = page.evaluate("document.activeElement.value")
    assert chosen in page.evaluate("[...document.querySelectorAll('[role=option]')].map(o => o.innerText.trim())")
    page.keyboard.press("Enter")
    # WAI-ARIA combobox pattern: once the list closes the focus is on the combobox again, not on the page body.
    # Each frame's focus for a second and a half: the list's removal may leave the body focused for a frame or
    # two (100 ms at most) before the wiring (vdlab.js) gives the focus back; the dropdown's own return of the
    # focus came as much as 0.45 s later
    frames = page.evaluate(FOCUS_FRAMES_JS, 1500)
    on_body = sum(dt for dt, where in frames if where == "BODY")
    assert on_body < 100 and frames[-1][1] == "vehicle-library", frames
    page.wait_for_selector(f"#vehicle-status:has-text('library vehicle {chosen}')", timeout=60_000)
    assert focused(page)["id"] == "vehicle-library", focused(page)  # and it stays there when the screen has answered


def test_curve_table_by_keyboard(wide):
    """A curve table: Enter makes its first cell active, the arrows move, typing edits, Tab leaves it."""
    page = wide
    show(page, "vehicle")
    table = page.locator(".curve-block .dash-spreadsheet-container").first
    assert "table" in table.get_attribute("aria-label")
    table.focus()
    page.keyboard.press("Enter")
    page.wait_for_selector(".curve-block td.dash-cell.focused[data-dash-row='0']")
    page.keyboard.press("ArrowDown")
    page.wait_for_selector(".curve-block td.dash-cell.focused[data-dash-row='1']")
    page.keyboard.type("7")
    page.keyboard.press("Enter")
    cell = page.locator(".curve-block td.dash-cell[data-dash-row='1']").first
    page.wait_for_function("e => e.innerText.trim() === '7'", arg=cell.element_handle())
    page.keyboard.press("Tab")
    assert "add row" in focused(page)["text"]  # out of the table, to the control after it


def test_help_icon_shows_its_text_on_keyboard_focus(wide):
    page = wide
    show(page, "vehicle")
    icon = page.locator("#row-general\\.mass .help-icon")
    icon.focus()
    page.keyboard.press("Shift+Tab")  # focus by keyboard, so that :focus-visible applies
    page.keyboard.press("Tab")
    assert page.evaluate("document.activeElement.classList.contains('help-icon')")
    shown = page.evaluate("getComputedStyle(document.activeElement, '::after').content")
    assert "Total vehicle mass" in shown, shown
    assert "Total vehicle mass" in icon.get_attribute("aria-label")
    page.screenshot(path=str(SHOTS / "a11y_help_icon_focus.png"))


# -- axe on every screen, three ways --------------------------------------------------------------------------------

def test_axe_light(wide):
    page = wide
    check_axe(page, "light", ("structure", "contrast"))


def test_axe_dark_and_figure_contrast(app_page):
    """The dark scheme changes colours only (the same page): colour contrast on every screen, and the figures."""
    page = mode(app_page, scheme="dark")
    bg = page.evaluate("getComputedStyle(document.body).backgroundColor")
    assert page.evaluate("c => vdlabContrast(c, 'rgb(0, 0, 0)')", bg) < 1.5, f"the page is not dark: {bg}"
    figures = {}

    def figure_text(page, key):
        texts = page.evaluate("""() => [...document.querySelectorAll('#screen-panel .js-plotly-plot')].flatMap(g => {
            const plotBg = getComputedStyle(g.querySelector('.bg') || document.body).fill;
            const pageBg = getComputedStyle(document.body).backgroundColor;
            return [...g.querySelectorAll('.xtick text, .ytick text, .xtitle, .ytitle, .legendtext, .gtitle')]
              .map(t => ({text: t.textContent, fill: getComputedStyle(t).fill,
                          ratio: Math.min(vdlabContrast(getComputedStyle(t).fill, pageBg),
                                          t.closest('.legend') ? 99 : vdlabContrast(getComputedStyle(t).fill, plotBg))}));
            })""")
        figures[key] = len(texts)
        low = [t for t in texts if t["ratio"] < 4.5]
        assert not low, f"{key}: figure text below 4.5:1 in the dark scheme: {low[:3]}"

    check_axe(page, "dark", ("contrast",), each=figure_text)
    print(f"\nfigure labels checked per screen (dark): {figures}")
    assert sum(figures.values()) > 0, "no figure on any screen was checked"


def test_narrow_window_menu_and_no_horizontal_overflow(app_page):
    """At 390 px: the menu by keyboard, no horizontal overflow, and axe (every rule but colour contrast: the
    colours are those of the light run, only the layout differs)."""
    page = mode(app_page, width=NARROW)
    show(page, KEYS[0])
    assert page.is_hidden("#screens") and page.is_visible("#screens-menu")
    assert page.get_attribute("#screens-menu", "aria-expanded") == "false"
    assert "Vehicle data" in page.inner_text("#screens-menu")
    page.focus("#screens-menu")  # the menu by keyboard: open, move down, pick, and the focus is back on the button
    page.keyboard.press("Enter")
    page.wait_for_selector("#screens", state="visible")
    assert page.get_attribute("#screens-menu", "aria-expanded") == "true"
    page.wait_for_function("document.activeElement.id === 'tab-vehicle'")
    page.keyboard.press("ArrowDown")
    assert focused(page)["id"] == f"tab-{KEYS[1]}"
    page.screenshot(path=str(SHOTS / "a11y_narrow_menu_open.png"))
    page.keyboard.press("Enter")
    page.wait_for_selector(f"#screen-{KEYS[1]}", state="visible")
    page.wait_for_selector("#screens", state="hidden")
    assert focused(page)["id"] == "screens-menu"
    page.keyboard.press("Enter")
    page.wait_for_selector("#screens", state="visible")
    page.keyboard.press("Escape")
    page.wait_for_selector("#screens", state="hidden")

    widths = {}

    def width(page, key):
        widths[key] = page.evaluate("document.documentElement.scrollWidth")

    check_axe(page, "narrow", ("structure",), each=width)
    print(f"\nscrollWidth at {NARROW} px: {widths}")
    assert all(w <= NARROW for w in widths.values()), f"wider than the {NARROW} px window: {widths}"
