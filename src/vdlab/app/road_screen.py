"""The road and path parts of the Closed loop screen: road picker, path editor and their figures.

The road picker offers flat ground, the roads of the library (a grade, a
banked curve, a μ-split straight: :func:`vdlab.app.closed_loop_spec.library_roads`)
and an uploaded road file (the TOML format of :func:`vdlab.io.road_files.read_road_toml`,
parsed when uploaded), with a friction scale and ISO 8608 roughness (class
and seed). The path is the road's centreline or points typed in the text box
(one ``x, y`` per line, in m) or added by clicking on the plan view. The
figures show the plan (road, lane edges, path) and the road's grade, bank and
friction against distance.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
from dash import dcc, html
from plotly.subplots import make_subplots

from vdlab.app import closed_loop_spec as cls
from vdlab.app import common, limits
from vdlab.app import help as help_screen

CLICK_GRID = 5.0  # m between the plan view's clickable points
ROAD_FIELDS = (  # (key, label, unit shown, default, help)
    ("road.friction", "friction scale", "", "", "A factor on the road's friction coefficient (blank: 1); e.g. "
     "0.5 for a wet road. The map's own friction (a μ-split) is scaled with it."),
    ("road.seed", "roughness seed", "", "1", "Seed of the random phases of the ISO 8608 profile: the same seed "
     "gives the same road."),
)


def field(key, label, control, unit="", doc="") -> html.Div:
    """A row of the screen's form: label, control, unit, help (shown on focus), error."""
    return html.Div([
        html.Label(label, className="param-label",
                   htmlFor=common.dom_id(control.id) if getattr(control, "id", None) is not None else None),
        control,
        html.Span(unit, className="param-unit"),
        help_screen.tip(doc, f"cl-{key}") if doc else html.Span(),
        html.Span("", className="param-typical"),
        html.Div(id={"type": "cl-error", "key": key}, className="param-error"),
    ], className="param-row")


def text_input(key, value="", placeholder=""):
    return dcc.Input(id={"type": "cl", "key": key}, type="text", value=value, debounce=True, className="param-input",
                     placeholder=placeholder)


def road_options(uploaded: str | None = None) -> list[dict]:
    out = [{"label": "flat ground (no road map)", "value": cls.FLAT}]
    out += [{"label": f"library: {name}", "value": name} for name in cls.library_roads()]
    if uploaded:
        out.append({"label": f"uploaded: {uploaded}", "value": cls.UPLOADED})
    return out


def road_section() -> html.Div:
    rows = [
        field("road.name", "road", dcc.Dropdown(id={"type": "cl", "key": "road.name"}, options=road_options(),
                                                value=cls.FLAT, clearable=False, className="param-input"),
              doc="The road under the wheels: flat ground, a library road (hill_10pct: a 10 % grade; banked_curve: "
                  "a curve banked 10 %; mu_split: friction 0.9 left, 0.2 right) or an uploaded road file."),
        field("road.roughness", "ISO 8608 roughness",
              dcc.Dropdown(id={"type": "cl", "key": "road.roughness"}, options=list(cls.ROUGHNESS_CLASSES),
                           value="none", clearable=False, className="param-input"),
              doc="Random road profile of an ISO 8608 class (A smoothest to H), laid over the road's length on both "
                  "wheel tracks; needs a road map."),
    ]
    rows += [field(k, label, text_input(k, default, placeholder="1" if k == "road.friction" else ""), unit, doc)
             for k, label, unit, default, doc in ROAD_FIELDS]
    return html.Div([
        html.H4("Road"),
        html.Div([dcc.Upload(id="road-upload",
                             children=html.Button("Upload road file (.toml, .csv or OpenDRIVE .xodr)...",
                                                  type="button"),
                             accept=".toml,.csv,.xodr", max_size=limits.MAX_UPLOAD_BYTES),
                  common.docs_link("model/road.md", "road files in the manual")], className="toolbar"),
        html.Div(id="road-upload-message"),
        *rows,
        html.Div(id="road-info", className="muted"),
    ], className="screen-section")


def path_section() -> html.Div:
    return html.Div([
        html.H4("Path"),
        field("path.source", "path", dcc.RadioItems(id={"type": "cl", "key": "path.source"},
                                                  options=[{"label": " points below", "value": "points"},
                                                           {"label": " the road's centreline", "value": "road"}],
                                                  value="points", inline=True),
              doc="What the driver follows: the points below (x, y in m, one per line, joined by a smooth curve), "
                  "or the centreline of the road picked."),
        field("path.points", "points (x, y in m)",
              dcc.Textarea(id={"type": "cl", "key": "path.points"}, value=cls.DEFAULT_POINTS, rows=7,
                           className="points-input"),
              doc="One point per line, 'x, y' in m; click on the plan view to add a point at the end. At least 2, "
                  f"at most {cls.MAX_POINTS} points."),
        html.Div([html.Button("Clear points", id="path-clear", type="button"),
                  html.Button("Remove last point", id="path-undo", type="button")], className="toolbar"),
    ], className="screen-section")


def _lane_edges(road):
    x, y, heading, width = (road.column(c) for c in ("x", "y", "heading", "lane_width"))
    nx, ny = -np.sin(heading), np.cos(heading)
    return ((x + nx * width / 2, y + ny * width / 2), (x - nx * width / 2, y - ny * width / 2))


def plan_figure(road, points, path=None) -> go.Figure:
    """The plan view: road and lane edges, the points, the path the driver follows, a grid to click on."""
    fig = go.Figure()
    xs, ys = [], []
    if road is not None:
        (lx, ly), (rx, ry) = _lane_edges(road)
        fig.add_scatter(x=road.column("x"), y=road.column("y"), mode="lines", name="road centreline",
                        line=dict(color="#888", dash="dash", width=1))
        for ex, ey, side in ((lx, ly, "left"), (rx, ry, "right")):
            fig.add_scatter(x=ex, y=ey, mode="lines", name=f"lane edge ({side})", line=dict(color="#444", width=1),
                            showlegend=side == "left")
        xs += [lx, rx]
        ys += [ly, ry]
    if path is not None:
        fig.add_scatter(x=path.x, y=path.y, mode="lines", name="path followed", line=dict(color="#1a56b0", width=2))
        xs.append(path.x)
        ys.append(path.y)
    if points is not None and len(points):
        fig.add_scatter(x=points[:, 0], y=points[:, 1], mode="markers+text", name="points",
                        text=[str(k) for k in range(1, len(points) + 1)], textposition="top center",
                        marker=dict(size=8, color="#e8590c"))
        xs.append(points[:, 0])
        ys.append(points[:, 1])
    allx = np.concatenate(xs) if xs else np.array([0.0, 300.0])
    ally = np.concatenate(ys) if ys else np.array([-50.0, 50.0])
    x0, x1 = np.floor(allx.min() / 50 - 1) * 50, np.ceil(allx.max() / 50 + 1) * 50
    y0, y1 = np.floor(ally.min() / 50 - 1) * 50, np.ceil(ally.max() / 50 + 1) * 50
    gx, gy = np.meshgrid(np.arange(x0, x1 + 1e-9, CLICK_GRID), np.arange(y0, y1 + 1e-9, CLICK_GRID))
    if gx.size <= 20_000:
        fig.add_scatter(x=gx.ravel(), y=gy.ravel(), mode="markers", name="click to add a point",
                        marker=dict(size=5, color="rgba(26, 86, 176, 0.025)"), hovertemplate="add (%{x}, %{y})"
                        "<extra></extra>", showlegend=False)
    fig.update_layout(title="Plan view (click to add a point)", height=460, margin=dict(l=60, r=10, t=40, b=40),
                      legend=dict(orientation="h", y=-0.15), clickmode="event")
    fig.update_xaxes(title="X [m]")
    fig.update_yaxes(title="Y [m]", scaleanchor="x", scaleratio=1)
    return fig


def profile_figure(road) -> go.Figure:
    """Grade, bank and friction of the road against distance (a note for flat ground)."""
    if road is None:
        fig = go.Figure()
        fig.update_layout(height=160, margin=dict(l=10, r=10, t=10, b=10), annotations=[dict(
            text="flat ground: grade 0, bank 0, friction 1 (times the scale)", showarrow=False)])
        fig.update_xaxes(visible=False)
        fig.update_yaxes(visible=False)
        return fig
    s = road.column("s")
    rows = 4 if road.profile is not None else 3
    fig = make_subplots(rows=rows, cols=1, shared_xaxes=True, vertical_spacing=0.05)
    fig.add_scatter(x=s, y=100 * road.column("grade"), name="grade [%]", row=1, col=1)
    fig.add_scatter(x=s, y=100 * road.column("bank"), name="bank [%] (+: left edge up)", row=2, col=1)
    fig.add_scatter(x=s, y=road.column("friction_left"), name="friction, left", row=3, col=1, line_shape="hv")
    fig.add_scatter(x=s, y=road.column("friction_right"), name="friction, right", row=3, col=1, line_shape="hv",
                    line=dict(dash="dot"))
    titles = [(1, "grade [%]"), (2, "bank [%]"), (3, "μ")]
    if road.profile is not None:  # the surface profile, every 0.25 m at most (the plot's resolution)
        step = max(1, int(round(0.25 / road.profile.ds)))
        ps = road.profile.s[::step]
        fig.add_scatter(x=ps, y=1e3 * road.profile.left[::step], name="surface height, left track [mm]", row=4,
                        col=1, line=dict(width=1))
        fig.add_scatter(x=ps, y=1e3 * road.profile.right[::step], name="surface height, right track [mm]", row=4,
                        col=1, line=dict(width=1, dash="dot"))
        titles.append((4, "height [mm]"))
    for row, title in titles:
        fig.update_yaxes(title_text=title, row=row, col=1)
    fig.update_xaxes(title_text="distance along the road s [m]", row=rows, col=1)
    fig.update_layout(title=f"{road.name or 'road'}: grade, bank, friction" + (" and surface" if rows == 4 else ""),
                      height=140 * rows, margin=dict(l=60, r=10, t=40, b=40))
    return fig


def road_info(road, roughness: str) -> str:
    if road is None:
        return "flat ground"
    grade, bank = road.column("grade"), road.column("bank")
    mu = np.concatenate([road.column("friction_left"), road.column("friction_right")])
    rough = f", ISO 8608 class {roughness} roughness" if roughness not in ("", "none") else ""
    return (f"{road.name or 'road'}: {road.length:.0f} m, grade {100 * grade.min():.3g} to {100 * grade.max():.3g} %, "
            f"bank {100 * bank.min():.3g} to {100 * bank.max():.3g} %, friction {mu.min():.3g} to {mu.max():.3g}, "
            f"lane {road.column('lane_width').min():.3g} m{rough}")
