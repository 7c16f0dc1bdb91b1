"""The vehicle screen's requests as the page sends them, with every field of the form the server rendered.

The renderer sends the value of every field of the vehicle form with each of the screen's actions (an edit, a
library pick, an upload), so a form the server renders must fit the bounds its requests are checked against
(:func:`vdlab.app.limits.check_request`); a vehicle with a longer text had every later action of its tab refused
unread, a confirmed pick of the SUV (whose estimate notes have about 2 000 characters) the first seen. Hostile
and odd values and uploads are answered at their field with what was expected, never with a traceback, and an
edit refused leaves the other edits in force; an edit in a second tab of the browser (one session), or edits sent
before the answer to the last one, never undo another edit.

In process through Flask's test client (:class:`dash_requests.DashClient`); no run is made.
"""

from __future__ import annotations

import base64
import json
import math
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

pytest.importorskip("dash", reason="dash is not installed")

import vdlab  # noqa: E402
from vdlab.app import common, jobs, limits, vehicle_data  # noqa: E402
from vdlab.app.main import create_app  # noqa: E402

from dash_requests import DashClient, find  # noqa: E402  (tests/app is on the path of its own tests)

LIBRARY = Path(vdlab.__file__).resolve().parent / "library"
TIRE_FILE = next(LIBRARY.rglob("*.tir"))
TRACEBACK_MARKS = ("Traceback", 'File "', "site-packages", "/work/", str(Path.home()))


@pytest.fixture(scope="module")
def app():
    app = create_app(queue=jobs.JobQueue(workers=1))  # no run is queued: the worker never starts
    yield app
    app.vdlab_queue.shutdown()


@pytest.fixture
def client(app):
    return DashClient(flask_client=app.server.test_client())


class Form:
    """The vehicle form of one tab as its page holds it: every field and curve table with its value."""

    def __init__(self, client: DashClient, tree):
        self.client = client
        self.sid: str | None = None
        self.store = None  # the page's vehicle-store: the revision of the vehicle its form shows
        self.load(tree)

    def load(self, tree) -> None:
        """Take the fields of a rendered form (a layout, or the render callback's ``vehicle-form``)."""
        self.fields, self.tables, self.sections = {}, {}, []
        stack = [tree]
        while stack:
            node = stack.pop()
            if isinstance(node, dict):
                props = node.get("props")
                cid = props.get("id") if isinstance(props, dict) else None
                if isinstance(cid, dict) and cid.get("type") == "param":
                    self.fields[cid["path"]] = props.get("value")
                elif isinstance(cid, dict) and cid.get("type") == "curve-table":
                    self.tables[cid["key"]] = props.get("data")
                elif isinstance(cid, dict) and cid.get("type") == "section-error":
                    self.sections.append(cid)
                stack.extend(node.values())
            elif isinstance(node, list):
                stack.extend(node)

    def action(self, trigger: str, library=None, upload=None, filename=None, confirmed=None, edit=None):
        """The screen's callback as the renderer posts it; ``edit``: (path, text) typed into the form first."""
        if edit is not None:
            self.fields[edit[0]] = edit[1]
        check = None
        if upload is not None:
            check = {"name": filename, "bytes": len(upload) * 3 // 4, "at": 1, "refused": False}
        changed = {"library": "vehicle-library.value", "upload": "vehicle-upload-check.data",
                   "confirm": "vehicle-confirm.submit_n_clicks",
                   "edit": json.dumps({"path": edit[0] if edit else "", "type": "param"}, sort_keys=True,
                                      separators=(",", ":")) + ".value"}[trigger]
        status, body = self.client.call(
            "..vehicle-store.data",
            inputs=[("vehicle-library", "value", library), ("vehicle-upload-check", "data", check),
                    ("vehicle-apply", "n_clicks", None), ("vehicle-confirm", "submit_n_clicks", confirmed),
                    [({"path": p, "type": "param"}, "value", v) for p, v in self.fields.items()],
                    [({"key": k, "type": "curve-table"}, "data", v) for k, v in self.tables.items()]],
            state=[("vehicle-upload", "contents", upload), ("vehicle-upload", "filename", filename),
                   ("session-id", "data", self.sid), ("vehicle-store", "data", self.store)],
            outputs=[("vehicle-store", "data"), [({"path": p, "type": "param-error"}, "children")
                                                 for p in self.fields],
                     [(cid, "children") for cid in self.sections],
                     ("vehicle-errors", "children"), ("vehicle-confirm", "displayed"),
                     ("vehicle-confirm", "message"), ("vehicle-upload", "contents"), ("vehicle-note", "children")],
            changed=[changed])
        if isinstance(body, dict) and "vehicle-store" in body.get("response", {}):
            self.store = body["response"]["vehicle-store"]["data"]
        return status, body

    def render(self, store) -> str:
        """The form rendered again for ``store`` (what the page then holds); returns the vehicle's status text."""
        status, body = self.client.call("..vehicle-form.children", inputs=[("vehicle-store", "data", store)],
                                        state=[("session-id", "data", self.sid)],
                                        outputs=[("vehicle-form", "children"), ("vehicle-status", "children"),
                                                 ("vehicle-derived", "children")])
        assert status == 200, body
        response = body["response"]
        if "vehicle-form" in response:
            self.load(response["vehicle-form"]["children"])
        return json.dumps(response["vehicle-status"])


def page_load(client: DashClient) -> Form:
    sid, layout = client.session()
    form = Form(client, find(layout, "vehicle-form"))
    form.sid, form.store = sid, find(layout, "vehicle-store")["data"]
    return form


def data_url(raw: bytes, mime: str = "application/octet-stream") -> str:
    return f"data:{mime};base64," + base64.b64encode(raw).decode()


def assert_answered(status, body):
    """A normal answer (200), with no traceback or server path in it."""
    assert status == 200, (status, str(body)[:500])
    text = json.dumps(body)
    assert not any(mark in text for mark in TRACEBACK_MARKS), text[:500]
    return text


# -- a confirmed pick over an edit, then an upload -------------------------------------------------

def test_an_upload_after_a_confirmed_pick_over_an_edit_is_answered_and_after_a_reload(client):
    form = page_load(client)
    status, body = form.action("edit", edit=("general.mass", "1450"))
    assert "applied: general.mass" in assert_answered(status, body)
    status, body = form.action("library", library="suv")
    assert body["response"]["vehicle-confirm"]["displayed"] is True  # asks first: the edit would be lost
    status, body = form.action("confirm", library="suv", confirmed=1)
    assert_answered(status, body)
    assert "library vehicle suv" in form.render(body["response"]["vehicle-store"]["data"])
    for attempt in ("same page", "reloaded"):
        if attempt == "reloaded":
            form = page_load(client)  # the session (the cookie's) keeps the SUV
            assert form.fields["info.name"] == "suv"
        status, body = form.action("upload", upload=data_url(TIRE_FILE.read_bytes()), filename=TIRE_FILE.name)
        assert "tire property file" in assert_answered(status, body), attempt


def test_the_form_of_every_library_vehicle_fits_the_requests_of_its_page(client):
    form = page_load(client)
    for name in vdlab.list_vehicles():
        status, body = form.action("library", library=name)
        assert_answered(status, body)
        if body["response"].get("vehicle-confirm", {}).get("displayed"):  # the last car's edit: asked first
            status, body = form.action("confirm", library=name, confirmed=1)
            assert_answered(status, body)
        assert f"library vehicle {name}" in form.render(body["response"]["vehicle-store"]["data"]), name
        # every field as rendered, sent back with one edit: the request is read and that edit alone applied
        status, body = form.action("edit", edit=("general.mass", "1234"))
        note = body["response"]["vehicle-note"]["children"]["props"]["children"]
        assert_answered(status, body)
        assert note == "applied: general.mass", (name, note)


# -- the bound of a request names the field -----------------------------------------------------------

def test_a_value_too_long_is_refused_naming_its_field():
    field = {"id": {"path": "general.mass", "type": "param"}, "property": "value"}
    at_limit = {**field, "value": "1" * limits.MAX_TEXT_FIELD_CHARS}
    assert limits.check_request({"inputs": [[at_limit]]}) is None  # a form field holds a long text
    why = limits.check_request({"inputs": [[{**at_limit, "value": at_limit["value"] + "1"}]]})
    assert why.startswith("general.mass.value: ") and f"{limits.MAX_TEXT_FIELD_CHARS + 1} characters" in why
    other = {"id": "exec-label", "property": "value", "value": "x" * (limits.MAX_VALUE_CHARS + 1)}
    assert limits.check_request({"state": [other]}).startswith("exec-label.value: ")  # other values keep their bound


def test_a_vehicle_with_a_text_longer_than_the_form_holds_is_refused_at_its_field(client):
    import re

    raw = (LIBRARY / "compact_hatchback.toml").read_text(encoding="utf-8")
    note = "x" * (limits.MAX_TEXT_FIELD_CHARS + 1)
    long = re.sub(r'^description = "[^"]*"$', f'description = "{note}"', raw, count=1, flags=re.M)
    assert long != raw  # the library file sets [info] description on a line of its own
    form = page_load(client)
    status, body = form.action("upload", upload=data_url(long.encode(), "text/plain"), filename="long.toml")
    text = assert_answered(status, body)
    assert "info.description" in text and f"at most {limits.MAX_TEXT_FIELD_CHARS}" in text
    assert "the vehicle was not changed" in text


# -- odd and hostile uploads ------------------------------------------------------------------------

GOOD = (LIBRARY / "compact_hatchback.toml").read_bytes()
ODD_UPLOADS = {  # file -> (bytes, what the answer must say: the field or the reason)
    "empty.toml": (b"", "general.mass"),  # every required parameter missing, each named
    "photo.toml": (bytes(range(256)) * 4, "binary"),
    "latin1.toml": (GOOD.replace(b"[info]", "[info]\n# Citro\u00ebn".encode("latin-1"), 1), "not UTF-8"),
    "utf16.toml": (GOOD.decode().encode("utf-16"), "UTF-16"),
    "nested.toml": (b"a = " + b"[" * 5000 + b"]" * 5000, "nested more than"),  # past the parser's stack
    "unknown_section.toml": (GOOD + b"\n[rocket]\nthrust = 5\n", "rocket: unknown key 'rocket'"),
    "unknown_key.toml": (GOOD.replace(b"[general]", b"[general]\nmasss = 1500", 1), "masss"),
    "broken.toml": (b"[info\nname = 1", "not valid TOML"),
    "huge_line.toml": (b"x = '" + b"a" * 200_000 + b"'", "x: unknown key 'x'"),
}


def test_an_odd_upload_is_refused_naming_why_and_the_vehicle_stays(app, client):
    form = page_load(client)
    session = app.vdlab_sessions.get(form.sid)  # in process, outside a request: the server's own record
    revision = session.revision
    for name, (raw, expected) in ODD_UPLOADS.items():
        status, body = form.action("upload", upload=data_url(raw), filename=name)
        text = assert_answered(status, body)
        assert expected in text and "the vehicle was not changed" in text, (name, text[:800])
        assert "vehicle-store" not in body["response"], name  # left as it was: nothing renders the form again
        assert session.revision == revision and session.vehicle.source == "library vehicle compact_hatchback"


def test_a_vehicle_file_as_editors_save_it_is_read_and_named_without_controls(client):
    form = page_load(client)
    saved = {"bom.toml": b"\xef\xbb\xbf" + GOOD,  # a byte-order mark, as some editors on Windows write it
             "crlf.toml": GOOD.replace(b"\n", b"\r\n"),  # Windows line ends
             # U+202E (right-to-left override) would show "gnp.toml" as "lmot.png"; the client's folders go
             "..\\..\\x/\u202egnp.toml": GOOD}
    for name, raw in saved.items():
        status, body = form.action("upload", upload=data_url(raw, "text/plain"), filename=name)
        assert_answered(status, body)
        assert body["response"]["vehicle-store"]["data"]["name"] == "compact_hatchback", name
        shown = name.replace("\u202e", "").rsplit("/", 1)[-1]
        assert f"(upload: {shown})" in form.render(body["response"]["vehicle-store"]["data"]), name


# -- any value typed into a field ---------------------------------------------------------------------

MASS = next(p for p in common.parameters() if p.path == "general.mass")
# a plain number (ASCII digits, an optional exponent) is a mass in the field's unit, kg
PLAIN = re.compile(r"\s*[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]{1,3})?\s*", re.ASCII)
ODD_TEXTS = ["-0", "+0", "0", "1e308", "1e309", "-1e308", "1e-320", "nan", "NaN", "inf", "-inf", "Infinity",
             "0x5DC", "1_500", "\u0661\u0665\u0660\u0660", "1500\u00a0kg", "1.5 t", "1500 m", "1500 kg kg", "", " ",
             "\x00", "9**9**9", "1500 kg/m^99", "\U0001f4a5", "\u202e0051", "1" * 64, "1" * 65, "1e3 lb"]
typed = st.one_of(st.sampled_from(ODD_TEXTS), st.floats(allow_nan=True, allow_infinity=True).map(repr),
                  st.floats(*MASS.typical).map(lambda f: f"{f:.6g}"), st.text(max_size=80),
                  st.text(alphabet="0123456789.eE+- kgtlb/*^", max_size=30))


@pytest.fixture(scope="module")
def edited(app):
    """A tab with one edit applied (the drag coefficient): every later answer must keep it."""
    form = page_load(DashClient(flask_client=app.server.test_client()))
    status, body = form.action("edit", edit=("resistances.drag_coefficient", "0.317"))
    assert "applied: resistances.drag_coefficient" in assert_answered(status, body)
    return form, app.vdlab_sessions.get(form.sid)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=typed)
def test_any_value_typed_as_the_mass_is_applied_or_refused_at_its_field_and_the_other_edit_stays(edited, text):
    form, session = edited
    before, revision = session.vehicle.flat()["general.mass"], session.revision
    form.fields["general.mass"] = vehicle_data.field_value(MASS, before)  # what the page shows: the mass in use
    assume(text != form.fields["general.mass"])
    status, body = form.action("edit", edit=("general.mass", text))
    assert_answered(status, body)  # 80 characters at most: within every bound of a request
    response = body["response"]
    key = json.dumps({"path": "general.mass", "type": "param-error"}, separators=(",", ":"), sort_keys=True)
    at_mass = response[key]["children"]
    shown = [v["children"] for k, v in response.items() if k.endswith('-error"}') and v["children"] is not None]
    refused = (response.get("vehicle-errors") or {}).get("children")
    note = (response.get("vehicle-note", {}).get("children") or {}).get("props", {}).get("children")
    mass = session.vehicle.flat()["general.mass"]
    assert (note == "applied: general.mass") != (refused is not None), (text, note, refused)  # one answer
    if refused is not None:  # refused at the field, or where a cross-check puts it: the vehicle in use stays
        assert "1 problem(s) in form" in json.dumps(refused) or len(shown) > 1, (text, refused)
        assert shown and mass == before and session.revision == revision, (text, shown)
    else:
        assert math.isfinite(mass) and MASS.typical[0] / 100 <= mass <= MASS.typical[1] * 100  # the hard range
    plain = PLAIN.fullmatch(text) is not None
    if plain and MASS.typical[0] <= float(text) <= MASS.typical[1]:
        # within the typical range a plain number is the mass (the same float: no unit conversion for kg)
        assert refused is None and mass == float(text), (text, refused)
    elif plain and not MASS.typical[0] / 100 <= float(text) <= MASS.typical[1] * 100:
        assert at_mass is not None, text  # beyond the hard range (100 times the typical one): named at the field
    elif not re.search(r"[0-9]", text, re.ASCII):
        assert at_mass is not None, text  # no ASCII digit: no number to read
    assert session.vehicle.flat()["resistances.drag_coefficient"] == 0.317  # the other edit is never lost


# -- two tabs of one browser ------------------------------------------------------------------------

def test_an_edit_in_a_second_tab_never_undoes_the_first_tabs_edit(app, client):
    first, second = page_load(client), page_load(client)  # one cookie: one session, two forms
    assert first.sid == second.sid
    session = app.vdlab_sessions.get(first.sid)
    status, body = first.action("edit", edit=("general.mass", "1450"))
    assert "applied: general.mass" in assert_answered(status, body)
    # the second tab's form still shows the mass before (1380 kg): sent back with its own edit, it is no change
    status, body = second.action("edit", edit=("resistances.drag_coefficient", "0.29"))
    assert body["response"]["vehicle-note"]["children"]["props"]["children"] == \
        "applied: resistances.drag_coefficient"  # that edit alone
    assert_answered(status, body)
    flat = session.vehicle.flat()
    assert flat["general.mass"] == 1450.0 and flat["resistances.drag_coefficient"] == 0.29  # both in force


def test_edits_sent_before_the_answer_to_the_last_one_all_apply(app, client):
    form = page_load(client)
    session = app.vdlab_sessions.get(form.sid)
    shown = form.store
    for path, text in (("general.mass", "1460"), ("resistances.drag_coefficient", "0.3"),
                       ("general.cg_height", "0.56")):
        form.store = shown  # each request leaves before the answer to the one before it arrives
        status, body = form.action("edit", edit=(path, text))
        assert_answered(status, body)
        note = body["response"]["vehicle-note"]["children"]["props"]["children"]
        assert note.startswith("applied: ") and path in note, (path, note)  # with the earlier ones, sent again
    flat = session.vehicle.flat()
    assert (flat["general.mass"], flat["resistances.drag_coefficient"], flat["general.cg_height"]) == (1460.0, 0.3,
                                                                                                      0.56)
