"""Help: the Help screen, the help panel of every screen, and the help of every field.

* The Help screen lists what each screen does, and every parameter, channel
  and maneuver, generated from their declarations, with links to the manual
  (``docs/vehicle-data.md#<group>``, ``docs/channels.md``, ``docs/maneuvers.md``).
* :func:`panel` is the collapsible help at the top of each screen
  (:data:`SCREENS`: one entry per screen); F1, or ? outside a text field,
  opens and closes it (``assets/screens.js``).
* :func:`tip` is a field's help: a ? button that Tab reaches, whose
  ``aria-describedby`` names the help text; the text shows while the button or
  the field of its row has focus (``assets/screens.css``), and the field is
  described by it too when focused, so a screen reader reads it.
"""

from __future__ import annotations

from dash import html

from vdlab.app import common

TITLE = "Help"

# screen key -> (title, what it does, its manual page or None). Each screen shows its own entry in its help
# panel (panel()); the Help screen lists them all.
SCREENS = {
    "vehicle": ("Vehicle data", "Pick a library vehicle or upload a TOML vehicle file (parsed in memory, at most "
                f"{common.MAX_UPLOAD_BYTES // 1024} kB). Every parameter has a field in its display unit; type a "
                "plain number (in the unit shown) or a value with a unit ('30 kN/m'). Focus a field (or its ? "
                "button) to read its help. Curves are tables with a live plot. 'Apply changes' validates the whole "
                "vehicle: each problem is shown under its field and the last valid vehicle is kept. 'Download TOML' "
                "saves the current vehicle.", "vehicle-data.md"),
    "signals": ("Input signals", "Pick a maneuver of the catalogue and set its characteristic values (a standard "
                "test's values come from its declaration, in display units, each tagged [V] checked against a "
                "public source, [C] corroborated by open implementations or [R] default pending the standard "
                "text; a lane change previews its cones for the current vehicle), or build custom open-loop "
                "signals (steering wheel, throttle, brake, clutch, gear, road friction) from constants, steps, "
                "ramps, sines and tables. The preview plots each input over time.", "maneuvers.md"),
    "driver": ("Closed loop", "A closed-loop maneuver: the path to follow (typed or clicked points, or the "
               "centreline of a road), the road under the wheels (a library road with grade, bank or split "
               "friction, an uploaded road file, a friction scale and ISO 8608 roughness), the target speed and "
               "gear control, and the driver model's parameters (preview time and distance, response delay, "
               "gain, speed-loop times). 'Use this closed-loop maneuver' makes it the maneuver that the Execution "
               "screen runs; picking a maneuver on the Input signals screen replaces it again.", "model/driver.md"),
    "execution": ("Execution", "Initial speed and gear, simulation time, integration step and output rate (blank "
                  "fields take the maneuver's values; a standard test sets speed, gear and time itself). 'Run' "
                  "queues the run: runs go one after the other in a worker process while the page stays usable; "
                  "each run shows its progress, and a failed run its reason.", None),
    "outputs": ("Outputs", "Any channel on time plots (several channels and runs overlaid, loaded results "
                "among them), the trajectory, the g-g diagram, each tire's friction ellipse (Fx against Fy with "
                "the μ·Fz ellipse of the tire's peak friction) and the metrics table; download a run's channels as "
                "CSV or MAT.", "channels.md"),
    "anim": ("3-D", "One or two finished runs animated as cars: body roll, pitch and heave (with an exaggeration "
             "factor), wheels with steer and spin, tire forces as arrows, the road and the cones of a lane change; "
             "chase or fixed camera. Hover over a time plot and the cars move to that time; play, and the plots' "
             "cursor follows.", "getting-started.md"),
    "results": ("Saved results", "Load the results of an earlier run back: the channels.csv that 'vdlab run' or "
                "the Outputs screen wrote, or a .zip of a whole run folder (channels.csv with its summary.json). "
                "The file is checked (channel names, units, numbers, time increasing, size) and the run joins "
                "the runs of this tab, to plot and overlay with new runs on the Outputs screen.", "cli.md"),
    "compare": ("Model comparison", "Run the current vehicle and maneuver through several models of the ladder "
                "(kinematic, linear and nonlinear single track, the full model), as 'vdlab compare' does: yaw "
                "rate, lateral acceleration and sideslip against time, the trajectories and a table of peaks. A "
                "standard test is run by the full model and its recorded inputs drive the simpler models.",
                "models.md"),
    "tires": ("Tires", "The vehicle's tires (front and rear axle) or an uploaded .tir file: Fx(κ), Fy(α) and "
              "Mz(α) at several loads and a camber angle, the combined-slip friction ellipse, the characteristic "
              "values against load (peak friction, slip at the peak, slip and cornering stiffness), and the tire "
              "and aerodynamics theory of the current vehicle (as 'vdlab theory tires' and 'vdlab theory aero').",
              "model/tires.md"),
    "theory": ("Theory", "The analytical results for the current vehicle: performance diagram, maximum speed, "
               "gradeability and acceleration; ideal and installed braking-force distribution and lock order; "
               "skid and rollover speeds and understeer; quarter-car and pitch-bounce frequencies and ride "
               "comfort.", "theory/index.md"),
    "sensitivity": ("Sensitivity", "Sweep one parameter over a list of values (in its display unit) and plot a "
                    "statistic of a channel (or a maneuver metric) against it; each value is one run of the "
                    "current maneuver.", None),
    "help": ("Help", "What each screen does, and every parameter, channel and maneuver, generated from their "
             "declarations, with links to the manual. On every screen, F1 (or ? outside a text field) opens and "
             "closes that screen's help; Tab reaches each field's ? button, and focusing a field shows its help.",
             "index.md"),
}


def _dom_id(key: str) -> str:
    return "help-tip-" + "".join(c if c.isalnum() or c in "-_" else "-" for c in key)


def tip(text: str, key: str) -> html.Span:
    """A parameter's help: a ? button reachable by Tab, its text shown while the button or the field of its row
    has focus (and on hover); the button's ``aria-describedby`` names the text, and the page's script gives the
    row's field the same description when it is focused (``assets/screens.js``)."""
    tid = _dom_id(key)
    return html.Span([
        html.Button("?", type="button", className="help-button", **{"aria-label": "help",
                                                                  "aria-describedby": tid}),
        html.Span(text, id=tid, role="tooltip", className="help-tip"),
    ], className="help-wrap", **{"data-help-tip": tid})


def panel(key: str) -> html.Details | None:
    """The help panel at the top of screen ``key``: what it does and its manual page (F1 opens it)."""
    if key not in SCREENS:
        return None
    title, text, page = SCREENS[key]
    return html.Details([
        html.Summary(f"Help: {title}", className="screen-help-summary"),
        html.P(text),
        html.P([common.docs_link(page, f"{title} in the manual")]) if page else None,
        html.P("F1 (or ? outside a text field) opens and closes this help; Tab reaches each field's ? button; "
               "focusing a field shows its help.", className="muted"),
    ], className="screen-help", id=f"screen-help-{key}")


def parameter_tables() -> list:
    out = []
    group = None
    rows: list = []

    def flush():
        if group is not None:
            out.append(html.Div([
                html.H4([group, " ", common.docs_link("vehicle-data.md", "manual", anchor=group)],
                        id=f"help-{group}"),
                html.Table([html.Thead(html.Tr([html.Th(h) for h in ("parameter", "unit", "typical", "default",
                                                                     "description")])),
                            html.Tbody(list(rows))], className="help-table"),
            ]))

    for p in common.parameters():
        g = p.path.split(".")[0]
        if g != group:
            flush()
            group, rows = g, []
        unit, factor = common.display(p.unit, p.path)
        typical = f"{common.fmt(p.typical[0] * factor, 4)} to {common.fmt(p.typical[1] * factor, 4)}" \
            if p.typical else ""
        if p.required:
            default = "required"
        elif isinstance(p.default, (int, float)) and not isinstance(p.default, bool):
            default = common.fmt(p.default * factor)
        else:
            default = "" if p.default in (None, ()) else str(p.default)
        options = f" Options: {', '.join(p.options)}." if p.options else ""
        rows.append(html.Tr([html.Td(p.path, id=f"help-param-{p.path}"), html.Td(unit), html.Td(typical),
                             html.Td(default), html.Td(p.description + options)]))
    flush()
    return out


def channel_table() -> html.Div:
    from vdlab.app.outputs import registry

    chans = registry()
    if not chans:
        return common.note("the channel registry is not available yet", "warning")
    return html.Table([html.Thead(html.Tr([html.Th(h) for h in ("channel", "group", "unit", "description")])),
                       html.Tbody([html.Tr([html.Td(c.name), html.Td(c.group),
                                            html.Td(common.display(c.unit, c.name)[0]), html.Td(c.description)])
                                   for c in chans])], className="help-table")


def maneuver_table() -> html.Div:
    try:
        import vdlab.maneuvers as m

        entries = m.describe()
    except Exception as exc:
        return common.note(f"the maneuver catalogue is not available ({exc})", "warning")
    return html.Table([html.Tbody([html.Tr([html.Td(e.name), html.Td(e.kind), html.Td(e.description)])
                                   for e in entries])], className="help-table")


def layout() -> html.Div:
    screens = [html.Div([html.H4([title, " ", common.docs_link(page, "manual") if page else None]), html.P(text)])
               for title, text, page in SCREENS.values()]
    return html.Div([
        html.H3("Screens"), *screens,
        html.H3("Parameters"),
        html.P(["Generated from the parameter declarations. Values are SI inside; the forms show degrees, "
                "km/h, rpm and kN/m where the unit is rad, m/s, rad/s and N/m. ",
                common.docs_link("vehicle-data.md", "Vehicle data in the manual")]),
        *parameter_tables(),
        html.H3(["Output channels ", common.docs_link("channels.md", "manual")]), channel_table(),
        html.H3(["Maneuvers ", common.docs_link("maneuvers.md", "manual")]), maneuver_table(),
    ], id="help-page")
