"""Screen 1, vehicle data: pick or upload a vehicle, edit every parameter, download it.

The form is generated from the parameter declarations: one field per scalar
parameter (value in its display unit, unit, typical range, help text from the
description) and one editable table per curve (consecutive curve columns of a
section form one table: engine speed and torque, damper velocity and force,
inner and outer steer angle) with a live plot. An edit applies as soon as it is entered (Enter, or leaving
the field; a table cell when it is left): the Run, Theory and Sensitivity
screens always use what the form shows. "Apply changes" applies every field at
once. The edits go to ``Vehicle.with_changes``; an :class:`~vdlab.InputError`
puts each problem's message under its field and keeps the last valid vehicle,
which the message says is still the one in use. Picking a library vehicle
while the tab's vehicle has edits asks first (a confirmation dialog).

An upload is checked in the browser for its size before it is sent (a file
too large is refused there, with its size); every upload, even of the same
file again, is read and answers: the vehicle, or why not (a ``.tir`` file is a
tire file, named at a tire's ``tir_file`` field, not a vehicle; binary or not
TOML), and a refusal replaces the message of an earlier one.

The tab's vehicle lives in its server session (:mod:`vdlab.app.sessions`):
the page's ``vehicle-store`` holds a revision number only. A library pick must
name a library vehicle; an upload is parsed in memory; a tire file, uploaded or
typed, must be a ``.tir`` file of the library (:func:`vdlab.app.files.tire_file_problem`),
checked before anything looks for it.
"""

from __future__ import annotations

import base64
import binascii
from pathlib import PurePosixPath

import plotly.graph_objects as go
from dash import ALL, MATCH, Input, Output, State, ctx, dash_table, dcc, html, no_update

import vdlab
from vdlab.app import common, estimated, files, limits, uploads
from vdlab.errors import InputError, Problem
from vdlab.io.input_files import decode_utf8, parse_toml

TITLE = "Vehicle data"
TIRE_SUFFIXES = (".tir",)
# in the browser: the upload's size before it is sent; a file too large is refused there and never sent
UPLOAD_CHECK_JS = """
function(contents, filename, limit) {
    if (!contents) { return [window.dash_clientside.no_update, window.dash_clientside.no_update]; }
    const comma = contents.indexOf(',');
    const b64 = comma < 0 ? contents.length : contents.length - comma - 1;
    const bytes = Math.floor(b64 * 3 / 4) - (contents.endsWith('==') ? 2 : contents.endsWith('=') ? 1 : 0);
    const check = {name: filename || '', bytes: bytes, at: Date.now(), refused: bytes > limit};
    return [check, bytes > limit ? null : window.dash_clientside.no_update];
}
"""


# -- what the form is made of (from the declarations) -----------------------------

def groups() -> list[str]:
    """Top-level parameter groups in declaration order."""
    out: list[str] = []
    for p in common.parameters():
        g = p.path.split(".")[0]
        if g not in out:
            out.append(g)
    return out


def section_of(path: str) -> str:
    return path.rsplit(".", 1)[0]


def curve_tables() -> list[tuple[str, tuple]]:
    """(key, declarations) of each curve table: consecutive curves of one section, in pairs."""
    tables: list[tuple[str, tuple]] = []
    pending: list = []
    last_section = None

    def flush():
        for i in range(0, len(pending), 2):
            chunk = tuple(pending[i:i + 2])
            tables.append((chunk[0].path, chunk))
        pending.clear()

    for p in common.parameters():
        sec = section_of(p.path)
        if not p.is_curve or sec != last_section:
            flush()
        if p.is_curve:
            pending.append(p)
        last_section = sec
    flush()
    return tables


def _kind(p, value) -> str:
    if p.options:
        return "choice"
    if p.is_curve:
        return "curve"
    if isinstance(value, bool) or (value is None and isinstance(p.default, bool)):
        return "flag"
    if p.unit is None:
        if isinstance(value, (list, tuple)) or isinstance(p.default, (list, tuple)):
            return "texts" if (value and isinstance(value[0], str)) or p.default == () else "numbers"
        if value is None and p.default is None and "coefficient" in p.description.lower():
            return "numbers"
        return "text"
    return "quantity"


def field_value(p, value) -> object:
    """The value the field of ``p`` shows for the parameter value ``value`` (and a request sends back unchanged)."""
    kind = _kind(p, value)
    if kind == "choice":
        return value  # a dropdown holds the option itself; None when unset (a section the vehicle has not)
    if kind == "flag":
        return ["on"] if value else []
    if kind == "texts":
        return "\n".join(value or ())
    if kind == "numbers":
        return ", ".join(common.fmt(v) for v in value) if value else ""
    if kind == "quantity":
        return common.shown(value, p.unit, p.path)
    return "" if value is None else value


def _typical(p) -> str:
    if not p.typical:
        return ""
    unit, factor = common.display(p.unit, p.path)
    lo, hi = (common.fmt(v * factor, 4) for v in p.typical)
    return f"typical {lo} to {hi} {unit}".rstrip()


def _input(p, value, locked: bool = False):
    """The field of parameter ``p``; ``locked``: shown read-only (an assignment keeps it)."""
    kind = _kind(p, value)
    pid = {"type": "param", "path": p.path}
    if kind == "choice":
        return dcc.Dropdown(id=pid, options=list(p.options), value=field_value(p, value), clearable=False,
                            className="param-input", disabled=locked)
    if kind == "flag":
        return dcc.Checklist(id=pid, options=[{"label": " on", "value": "on", "disabled": locked}],
                             value=field_value(p, value), className="param-input")
    if kind == "texts":
        return dcc.Textarea(id=pid, value=field_value(p, value), className="param-input", rows=2, readOnly=locked)
    placeholder = "" if p.required else ("not set" if p.default is None else common.shown(p.default, p.unit, p.path)
                                         if kind == "quantity" else str(p.default))
    return dcc.Input(id=pid, type="text", value=field_value(p, value), debounce=True, className="param-input",
                     placeholder=placeholder, readOnly=locked, disabled=locked)


def field_row(p, value, locked: bool = False, note=None) -> html.Div:
    """The row of one parameter; ``note``: the estimate note of its value (marked, method in its help)."""
    name = p.path.rsplit(".", 1)[-1]
    unit = common.display(p.unit, p.path)[0]
    symbol = f" ({p.symbol})" if p.symbol else ""
    mark = [estimated.badge(note)] if note is not None else []
    help_text = f"{p.description}. {_typical(p)}".strip() + (f" {estimated.tooltip(note)}" if note else "")
    classes = " ".join(["param-row"] + (["locked"] if locked else []) + ([estimated.CSS_CLASS] if note else []))
    return html.Div([
        html.Label([name, html.Span(symbol, className="symbol"), *mark],
                   htmlFor=common.dom_id({"type": "param", "path": p.path}), className="param-label",
                   title=p.description + (f" {estimated.tooltip(note)}" if note else "")),
        _input(p, value, locked),
        html.Span(unit, className="param-unit"),
        common.help_icon(help_text),
        html.Span(_typical(p), className="param-typical"),
        html.Div(id={"type": "param-error", "path": p.path}, className="param-error"),
    ], className=classes, id=f"row-{p.path}")


def _table_rows(decls, flat) -> list[dict]:
    columns = [[common.display(p.unit, p.path)[1] * x for x in (flat.get(p.path) or ())] for p in decls]
    n = max((len(c) for c in columns), default=0)
    return [{p.path: (float(f"{c[i]:.6g}") if i < len(c) else None) for p, c in zip(decls, columns)}
            for i in range(n)]


def curve_block(key, decls, flat, locked: bool = False, notes=None) -> html.Div:
    columns = [{"id": p.path, "name": f"{p.path.rsplit('.', 1)[-1]} [{common.display(p.unit, p.path)[0] or '-'}]",
                "type": "numeric"} for p in decls]
    tid = {"type": "curve-table", "key": key}
    return html.Div([
        html.Div([html.Span(" · ".join(p.path.rsplit(".", 1)[-1] for p in decls), className="curve-title"),
                  *[estimated.badge(notes[p.path]) for p in decls if p.path in (notes or {})],
                  *[common.help_icon(p.description + (f" {estimated.tooltip(notes[p.path])}"
                                                      if p.path in (notes or {}) else "")) for p in decls]]),
        html.Div([
            html.Div([
                dash_table.DataTable(id=tid, columns=columns, data=_table_rows(decls, flat), editable=not locked,
                                     row_deletable=not locked, style_table={"maxHeight": "260px", "overflowY": "auto"},
                                     style_cell={"minWidth": "90px", "fontSize": "13px"}),
                html.Button("add row", id={"type": "curve-add", "key": key}, className="small-button",
                            disabled=locked),
            ], className="curve-table"),
            dcc.Graph(id={"type": "curve-plot", "key": key}, figure=curve_figure(decls, _table_rows(decls, flat)),
                      config={"displayModeBar": False}, className="curve-plot"),
        ], className="curve-body"),
        *[html.Div(id={"type": "param-error", "path": p.path}, className="param-error") for p in decls],
    ], className="curve-block")


def curve_figure(decls, rows) -> go.Figure:
    fig = go.Figure()
    if len(decls) >= 2:
        xs = [r.get(decls[0].path) for r in rows]
        for p in decls[1:]:
            fig.add_scatter(x=xs, y=[r.get(p.path) for r in rows], mode="lines+markers", name=p.path)
        fig.update_xaxes(title=columns_title(decls[0]))
        fig.update_yaxes(title=columns_title(decls[1]))
    fig.update_layout(height=240, margin=dict(l=50, r=10, t=10, b=40), showlegend=False)
    return fig


def columns_title(p) -> str:
    unit = common.display(p.unit, p.path)[0]
    return f"{p.path.rsplit('.', 1)[-1]} [{unit}]" if unit else p.path.rsplit(".", 1)[-1]


def section_block(section: str, decls, flat, tables, locked=None, notes=None) -> html.Div:
    """The fields of one section; ``locked(path)`` tells which are read-only (None: none); ``notes`` the
    estimate notes by path (:mod:`vdlab.app.estimated`)."""
    locked = locked or (lambda path: False)
    notes = notes or {}
    children = [html.Div(id={"type": "section-error", "section": section}, className="section-error")]
    done_curves = set()
    for p in decls:
        if p.is_curve:
            if p.path in done_curves:
                continue
            for key, tdecls in tables:
                if p in tdecls:
                    children.append(curve_block(key, tdecls, flat, any(locked(d.path) for d in tdecls), notes))
                    done_curves.update(d.path for d in tdecls)
            continue
        children.append(field_row(p, flat.get(p.path), locked(p.path), notes.get(p.path)))
    return html.Div(children, className="param-section")


def form(vehicle, locked=None, notes=None) -> list:
    """The whole form for ``vehicle``: one collapsible block per group, sub-groups side by side; ``locked(path)``
    marks the read-only parameters (an assignment's), ``notes`` the estimated ones."""
    flat = vehicle.flat()
    tables = curve_tables()
    by_section: dict[str, list] = {}
    for p in common.parameters():
        by_section.setdefault(section_of(p.path), []).append(p)
    blocks = []
    for g in groups():
        subs = [s for s in by_section if s == g or s.startswith(g + ".")]
        doc = type(getattr(vehicle.data, g)).__doc__ or ""
        head = html.Summary([g.capitalize(), html.Span(" " + doc.strip().splitlines()[0] if doc else "",
                                                       className="group-doc")])
        link = html.Span(common.docs_link("vehicle-data.md", "manual", anchor=g), className="summary-link")
        inner = [html.Div(id={"type": "section-error", "section": g}, className="section-error")] \
            if g not in subs else []
        columns = []
        for s in subs:
            block = section_block(s, by_section[s], flat, tables, locked, notes)
            if s == g:
                inner.append(block)
            else:
                columns.append(html.Div([html.H4(s.split(".", 1)[1]), block], className="sub-group"))
        if columns:
            inner.append(html.Div(columns, className="sub-groups"))
        blocks.append(html.Details([head, link, *inner], open=True, id=f"group-{g}", className="param-group"))
    return blocks


def derived_table(vehicle) -> html.Table:
    from vdlab.params.derived import DERIVED_UNITS

    rows = []
    for key, value in vehicle.derived.as_dict().items():
        unit = DERIVED_UNITS.get(key)
        shown_unit, factor = common.display(unit, key)
        if isinstance(value, (list, tuple)):
            if unit == "N*m" and key.endswith(("polynomial", "line")):
                continue  # fit coefficients: not a quantity to read
            text = ", ".join(common.fmt(v * factor, 5) for v in value)
        else:
            text = common.fmt(value * factor, 5)
        rows.append(html.Tr([html.Td(key), html.Td(text, className="num"), html.Td(shown_unit)]))
    return html.Table([html.Thead(html.Tr([html.Th("derived value"), html.Th("value"), html.Th("unit")])),
                       html.Tbody(rows)], className="derived-table")


def layout(vehicle, mode=None, notes=None) -> html.Div:
    """The screen; ``mode`` (:class:`vdlab.app.assignment_screen.StudentMode`): an assignment's vehicle, whose
    locked parameters are read-only, without the library picker and the upload."""
    locked = None if mode is None else (lambda path: not mode.is_editable(path))
    hidden = {"display": "none"} if mode is not None else {}
    note = [] if mode is None else [common.note(
        f"Assignment {mode.assignment.id}: your own variant of {mode.assignment.vehicle_name}. You may change "
        f"{', '.join(mode.assignment.editable) or 'nothing'}; the other parameters are read-only.", "info",
        id="vehicle-assignment-note")]
    return html.Div([
        *note,
        html.Div([
            html.Label("Library vehicle", htmlFor="vehicle-library", style=hidden),
            dcc.Dropdown(id="vehicle-library", options=[] if mode is not None else vdlab.list_vehicles(), value=None,
                         placeholder="pick a library vehicle", clearable=False,
                         style={"width": "260px", **hidden}, disabled=mode is not None),
            dcc.Upload(id="vehicle-upload", children=html.Button("Upload TOML..."), multiple=False,
                       style=hidden, disabled=mode is not None),
            dcc.Store(id="vehicle-upload-check"),
            html.Button("Apply changes", id="vehicle-apply", className="primary"),
            html.Button("Download TOML", id="vehicle-download-button"),
            dcc.Download(id="vehicle-download"),
            dcc.ConfirmDialog(id="vehicle-confirm"),
        ], className="toolbar"),
        dcc.Store(id="vehicle-upload-limit", data=common.MAX_UPLOAD_BYTES),
        html.Div(id="vehicle-status", className="status", children=_status(vehicle)),
        html.Div(id="vehicle-errors", className="general-errors"),
        html.Div(id="vehicle-note"),
        html.Div(id="vehicle-form", children=form(vehicle, locked, notes)),
        html.Details([html.Summary("Derived values"), html.Div(id="vehicle-derived",
                                                              children=derived_table(vehicle))],
                     className="param-group"),
    ])


def _status(vehicle, extra: str = "") -> list:
    """Name, description and origin of the vehicle (the session's label: never a server path)."""
    return [html.B(vehicle.name), f" — {vehicle.data.info.description}",
            html.Span(f" ({files.scrub(vehicle.source)})", className="muted", id="vehicle-source"),
            html.Span(extra, className="ok")]


def is_edited(session) -> bool:
    """Whether the tab's vehicle differs from the file it was loaded from (its label says ", edited")."""
    return str(getattr(session.vehicle, "source", "")) != session.origin


# -- turning form values into changes -------------------------------------------------

def changes_from_form(vehicle, values: dict[str, object], tables: dict[str, list[dict]], shown: dict | None = None
                      ) -> tuple[dict, list[Problem]]:
    """``with_changes`` arguments for the fields that differ from what the form showed, and the problems found.

    ``shown`` is the vehicle (flat) the form was rendered from, None: ``vehicle``. A field left as it was shown
    is no change, so that a tab whose form shows an older vehicle (another tab of the browser edited it since)
    applies its own edits onto the session's vehicle and never undoes the other tab's. Every value is bounded
    before it is read (:mod:`vdlab.app.limits`); a tire file must be one of the library
    (:func:`vdlab.app.files.tire_file_problem`).
    """
    flat = shown if shown is not None else vehicle.flat()
    decls = {p.path: p for p in common.parameters()}
    changes: dict = {}
    problems: list[Problem] = []
    for path, value in values.items():
        p = decls.get(path)
        if p is None:
            continue
        current = flat.get(path)
        if value == field_value(p, current):
            continue
        try:
            changes[path] = _field_change(p, current, value)
        except InputError as exc:
            problems += exc.problems
    for rows in tables.values():
        rows = [r for r in rows if isinstance(r, dict)] if isinstance(rows, list) else []
        columns = {k for r in rows for k in r if isinstance(k, str)}
        for path in columns:
            p = decls.get(path)
            if p is None:
                continue
            if len(rows) > limits.MAX_TABLE_ROWS:
                problems.append(Problem(path, f"got {len(rows)} rows, expected at most {limits.MAX_TABLE_ROWS}"))
                continue
            cells = [r.get(path) for r in rows]
            cells = [c for c in cells if c not in (None, "")]
            current = [common.fmt(x) for x in
                       (common.display(p.unit, path)[1] * v for v in (flat.get(path) or ()))]
            if [common.fmt(float(c)) if _is_number(c) else str(c) for c in cells] == current:
                continue
            if not cells and flat.get(path) is None:
                continue
            try:
                changes[path] = [common.to_change(c, p.unit, f"{path}[{i}]") for i, c in enumerate(cells)] \
                    if cells else None
            except InputError as exc:
                problems += [Problem(path, pr.message, pr.value) for pr in exc.problems]
    for path, value in changes.items():
        if path.endswith(".tir_file"):
            problem = files.tire_file_problem(path, value)
            if problem is not None:
                problems.append(problem)
    return changes, problems


def _field_change(p, current, value):
    """The change one field asks for (raises InputError for a value the field cannot take)."""
    kind = _kind(p, current)
    if kind == "flag":
        return bool(value)
    if kind == "texts":
        text = limits.text_value(p.path, value, limits.MAX_TEXT_FIELD_CHARS)
        return [line.strip() for line in text.splitlines() if line.strip()]
    if kind == "numbers":
        text = limits.text_value(p.path, value).strip()
        if not text:
            return None
        from vdlab.units import UnitError, to_si_list

        items = text.replace(";", ",").split(",")
        if len(items) > limits.MAX_TABLE_ROWS:
            raise InputError([Problem(p.path, f"got {len(items)} numbers, expected at most {limits.MAX_TABLE_ROWS}")])
        try:
            return list(to_si_list(", ".join(x.strip() for x in items), "1"))  # the unit parser's number grammar
        except UnitError as exc:
            raise InputError([Problem(p.path, f"{exc}; expected numbers separated by commas", text)]) from None
    if kind == "quantity":
        text = limits.text_value(p.path, value).strip()
        if not text:
            if p.required:
                raise InputError([Problem(p.path, "a value is required")])
            return p.default
        return common.to_change(text, p.unit, p.path)
    if isinstance(value, str):
        return limits.text_value(p.path, value, limits.MAX_TEXT_FIELD_CHARS)
    return value


def _is_number(c) -> bool:
    try:
        float(c)
        return True
    except (TypeError, ValueError):
        return False


def vehicle_from_upload(contents: str, filename: str | None):
    """Parse an uploaded vehicle file in memory (never written, never executed)."""
    return vehicle_and_notes_from_upload(contents, filename)[0]


def vehicle_and_notes_from_upload(contents: str, filename: str | None):
    """Parse an uploaded vehicle file in memory (never written, never executed): the vehicle and the estimate
    notes of its values (:mod:`vdlab.app.estimated`).

    Its tire files are checked (library files only) before the vehicle is built,
    so that nothing looks for a file the upload names elsewhere.
    """
    name = uploads.file_name(filename, "upload.toml")  # its last part, without controls (no right-to-left tricks)
    try:
        _, data = limits.text_value("upload", contents, limits.MAX_UPLOAD_CHARS).split(",", 1)
        raw = base64.b64decode(data, validate=True)
    except (ValueError, binascii.Error, InputError):
        raise InputError("the upload could not be read", source=name) from None
    if len(raw) > common.MAX_UPLOAD_BYTES:
        raise InputError(size_refusal(len(raw)), source=name)
    if PurePosixPath(name).suffix.lower() in TIRE_SUFFIXES:
        raise InputError(f"{name} is a tire property file, not a vehicle: a vehicle names its tire file at "
                         f"tire.front.tir_file / tire.rear.tir_file (the library's: "
                         f"{', '.join(files.library_tires()) or 'none'}); upload a vehicle TOML file here",
                         source=name)
    problem = uploads.text_problem(raw, "vehicle file (TOML)")
    if problem is not None:
        raise InputError(problem, source=name)
    text = decode_utf8(raw, "vehicle file", name)  # a byte-order mark (as some editors write) is dropped
    tire = parse_toml(text, f"upload: {name}").get("tire")  # nesting bounded: no recursion past the stack
    problems = files.tire_table_problems(tire)
    if problems:
        raise InputError(problems, source=f"upload: {name}")
    return vdlab.loads_vehicle(text, base_dir=files.library(), source=f"upload: {name}"), \
        estimated.notes_of_text(text)


def size_refusal(size: int) -> str:
    return (f"the file has {size:,} bytes; a vehicle file may have at most {common.MAX_UPLOAD_BYTES:,} bytes "
            "(a vehicle TOML file has a few kB)")


def _edit_summary(changes: dict) -> str:
    names = list(changes)
    return ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4 else "")


def show_problems(problems, field_ids, section_ids):
    """The problems under the fields and sections of the page (``field_ids``, ``section_ids``: those it has) and
    the rest at the top of the form; a problem of a field or section the page lacks is shown at the top, never
    dropped."""
    at_field, at_section, general = common.place_problems(problems)
    on_page = {i["path"] for i in field_ids}, {i["section"] for i in section_ids}
    general = [*general, *(f"{path}: {m}" for path, ms in at_field.items() if path not in on_page[0] for m in ms),
               *(f"{sec}: {m}" for sec, ms in at_section.items() if sec not in on_page[1] for m in ms)]
    fields = [common.error_list(at_field.get(i["path"], [])) if i["path"] in at_field else None for i in field_ids]
    secs = [common.error_list(at_section.get(i["section"], [])) if i["section"] in at_section else None
            for i in section_ids]
    return fields, secs, general


def register(app, sessions, mode=None) -> None:
    """``sessions`` holds each tab's vehicle; the page's ``vehicle-store`` gets its revision. ``mode``: the
    assignment mode, in which the vehicle is the student's variant and only its editable parameters change
    (the server refuses the others, whatever the page sends)."""
    locked = None if mode is None else (lambda path: not mode.is_editable(path))

    app.clientside_callback(UPLOAD_CHECK_JS, Output("vehicle-upload-check", "data"),
                            Output("vehicle-upload", "contents", allow_duplicate=True),
                            Input("vehicle-upload", "contents"), State("vehicle-upload", "filename"),
                            State("vehicle-upload-limit", "data"), prevent_initial_call=True)

    @app.callback(
        Output("vehicle-store", "data"),
        Output({"type": "param-error", "path": ALL}, "children"),
        Output({"type": "section-error", "section": ALL}, "children"),
        Output("vehicle-errors", "children"),
        Output("vehicle-confirm", "displayed"),
        Output("vehicle-confirm", "message"),
        Output("vehicle-upload", "contents"),
        Output("vehicle-note", "children"),
        Input("vehicle-library", "value"),
        Input("vehicle-upload-check", "data"),
        Input("vehicle-apply", "n_clicks"),
        Input("vehicle-confirm", "submit_n_clicks"),
        Input({"type": "param", "path": ALL}, "value"),
        Input({"type": "curve-table", "key": ALL}, "data"),
        State("vehicle-upload", "contents"),
        State("vehicle-upload", "filename"),
        State("session-id", "data"),
        State("vehicle-store", "data"),
        prevent_initial_call=True,
    )
    def vehicle_action(library, check, _apply, _confirmed, values, tables, upload, filename, session_id, shown):
        field_ids = [o["id"] for o in ctx.outputs_list[1]]
        section_ids = [o["id"] for o in ctx.outputs_list[2]]
        cleared = ([None] * len(field_ids), [None] * len(section_ids))
        unchanged = (no_update, [no_update] * len(field_ids), [no_update] * len(section_ids), no_update,
                     no_update, no_update, no_update, no_update)
        trigger = ctx.triggered_id
        if trigger is None:  # new fields on the page (a re-rendered form), not a user's action
            return unchanged
        edit = isinstance(trigger, dict) and trigger.get("type") in ("param", "curve-table")
        try:
            session = sessions.require(session_id)
            current = session.vehicle
            value_map = {s["id"]["path"]: v for s, v in zip(ctx.inputs_list[4], values)}
            table_map = {s["id"]["key"]: rows or [] for s, rows in zip(ctx.inputs_list[5], tables)}
            if mode is not None and trigger in ("vehicle-library", "vehicle-confirm", "vehicle-upload-check"):
                raise InputError([Problem("vehicle", f"the assignment {mode.assignment.id} sets the vehicle: "
                                          "only its editable parameters can change")])
            base = session.shown_at(shown)  # what this page's form shows (another tab may have changed it since)
            if trigger in ("vehicle-library", "vehicle-confirm"):
                if not library:
                    return unchanged
                if library not in vdlab.list_vehicles():
                    raise InputError([Problem("vehicle", f"got {limits._shown(library)}, expected a library "
                                              f"vehicle: {', '.join(vdlab.list_vehicles())}")])
                if trigger == "vehicle-library":
                    pending, _ = changes_from_form(current, value_map, table_map, base)
                    if is_edited(session) or pending:
                        edits = f"the edits of {current.name}" + (f" ({_edit_summary(pending)} not applied yet)"
                                                                  if pending else "")
                        return (no_update, *cleared, None, True,
                                f"Load the library vehicle {library}? This discards {edits}. Download the "
                                "TOML first to keep them.", no_update,
                                common.note(f"loading {library} waits for your answer: it discards the edits",
                                            "warning", id="vehicle-applied"))
                return session.set_vehicle(vdlab.load_vehicle(library), origin=f"library vehicle {library}"), \
                    *cleared, None, False, no_update, no_update, None
            if trigger == "vehicle-upload-check":
                if not isinstance(check, dict):
                    return unchanged
                name = uploads.file_name(str(check.get("name") or filename or "upload"), "upload")
                if check.get("refused") or not upload:
                    size = check.get("bytes")
                    raise InputError(size_refusal(int(size)) if isinstance(size, int) and not isinstance(size, bool)
                                     else "the file was not received", source=name)
                vehicle, notes = vehicle_and_notes_from_upload(upload, name)
                return session.set_vehicle(vehicle, origin=vehicle.source, notes=notes), *cleared, None, False, \
                    no_update, None, None
            changes, problems = changes_from_form(current, value_map, table_map, base)
            if mode is not None:
                problems = [*problems, *mode.locked_problems(changes)]
            if problems:
                raise InputError(problems, source="form")
            if not changes:
                note = None if edit else common.note("no changes to apply: the vehicle in use is what the form "
                                                     "shows (edits apply as they are entered)", id="vehicle-applied")
                return no_update, *cleared, None, no_update, no_update, no_update, note
            store = session.set_vehicle(current.with_changes(changes), edited=True)
            store["form"] = not edit  # an edit applied as typed: the form already shows it
            return store, *cleared, None, no_update, no_update, no_update, \
                common.note(f"applied: {_edit_summary(changes)}", "ok", id="vehicle-applied")
        except InputError as exc:
            fields, secs, general = show_problems(exc.problems, field_ids, section_ids)
            from_form = trigger not in ("vehicle-library", "vehicle-confirm", "vehicle-upload-check")
            source = "form" if from_form else exc.source  # an edit's cross-check too: the vehicle in use stays
            head = f"{len(exc.problems)} problem(s) in {source or 'the input'}; the vehicle was not changed"
            if source == "form":
                head += " (the runs and the theory use the last valid vehicle, as applied before)"
            reset = None if trigger == "vehicle-upload-check" else no_update  # the same file again is read again
            return no_update, fields, secs, html.Div([html.B(files.scrub(head)), common.error_list(general)],
                                                       className="error-box", id="vehicle-error-box"), \
                False, no_update, reset, None

    @app.callback(Output("vehicle-library", "value"), Input("vehicle-confirm", "cancel_n_clicks"),
                  prevent_initial_call=True)
    def keep_vehicle(_n):
        return None  # the pick was cancelled: the tab keeps its vehicle and the picker shows no new choice

    @app.callback(
        Output("vehicle-form", "children"),
        Output("vehicle-status", "children"),
        Output("vehicle-derived", "children"),
        Input("vehicle-store", "data"),
        State("session-id", "data"),
        prevent_initial_call=True,
    )
    def render(store, session_id):
        vehicle = sessions.require(session_id).vehicle
        keep = isinstance(store, dict) and store.get("form") is False  # an edit as typed: the fields show it
        notes = sessions.require(session_id).notes
        return no_update if keep else form(vehicle, locked, notes), _status(vehicle), derived_table(vehicle)

    @app.callback(
        Output({"type": "curve-table", "key": MATCH}, "data"),
        Input({"type": "curve-add", "key": MATCH}, "n_clicks"),
        State({"type": "curve-table", "key": MATCH}, "data"),
        State({"type": "curve-table", "key": MATCH}, "id"),
        prevent_initial_call=True,
    )
    def add_row(_n, rows, tid):
        rows = [r for r in rows if isinstance(r, dict)] if isinstance(rows, list) else []
        if len(rows) >= limits.MAX_TABLE_ROWS:
            return no_update
        decls = dict(curve_tables()).get(tid.get("key") if isinstance(tid, dict) else None, ())
        return rows + [{p.path: None for p in decls}]

    @app.callback(
        Output({"type": "curve-plot", "key": MATCH}, "figure"),
        Input({"type": "curve-table", "key": MATCH}, "data"),
        State({"type": "curve-table", "key": MATCH}, "id"),
        prevent_initial_call=True,
    )
    def replot(rows, tid):
        decls = dict(curve_tables()).get(tid.get("key") if isinstance(tid, dict) else None, ())
        rows = [r for r in rows if isinstance(r, dict)][:limits.MAX_TABLE_ROWS] if isinstance(rows, list) else []
        clean = [{p.path: (float(r.get(p.path)) if _is_number(r.get(p.path)) else None) for p in decls}
                 for r in rows]
        return curve_figure(decls, clean)

    @app.callback(
        Output("vehicle-download", "data"),
        Input("vehicle-download-button", "n_clicks"),
        State("session-id", "data"),
        prevent_initial_call=True,
    )
    def download(_n, session_id):
        session = sessions.require(session_id)
        safe = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in session.vehicle.name) or "vehicle"
        return dict(content=session.vehicle_store["toml"], filename=f"{safe}.toml")
