"""The vehicle screen's requests as the page sends them, with every field of the form the server rendered.

The renderer sends the value of every field of the vehicle form with each of the screen's actions (an edit, a
library pick, an upload), so a form the server renders must fit the bounds its requests are checked against
(:func:`vdlab.app.limits.check_request`); a vehicle with a longer text had every later action of its tab refused
unread, a confirmed pick of the SUV (whose estimate notes have about 2 000 characters) the first seen. Hostile
and odd values and uploads are answered at their field with what was expected, never with a traceback, and an
edit refused leaves the other edits in force.

In process through Flask's test client (:class:`dash_requests.DashClient`); no run is made.
"""

from __future__ import annotations

import base64
import json
import math
from pathlib import Path

import pytest

pytest.importorskip("dash", reason="dash is not installed")

import vdlab  # noqa: E402
from vdlab.app import jobs, limits  # noqa: E402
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
        self.load(tree)

    def load(self, tree) -> None:
        """Take the fields of a rendered form (a layout, or the render callback's ``vehicle-form``)."""
        self.fields, self.tables = {}, {}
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
        return self.client.call(
            "..vehicle-store.data",
            inputs=[("vehicle-library", "value", library), ("vehicle-upload-check", "data", check),
                    ("vehicle-apply", "n_clicks", None), ("vehicle-confirm", "submit_n_clicks", confirmed),
                    [({"path": p, "type": "param"}, "value", v) for p, v in self.fields.items()],
                    [({"key": k, "type": "curve-table"}, "data", v) for k, v in self.tables.items()]],
            state=[("vehicle-upload", "contents", upload), ("vehicle-upload", "filename", filename),
                   ("session-id", "data", self.sid)],
            outputs=[("vehicle-store", "data"), [({"path": p, "type": "param-error"}, "children")
                                                 for p in self.fields], [],
                     ("vehicle-errors", "children"), ("vehicle-confirm", "displayed"),
                     ("vehicle-confirm", "message"), ("vehicle-upload", "contents"), ("vehicle-note", "children")],
            changed=[changed])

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
    form.sid = sid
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


@pytest.mark.parametrize("name", vdlab.list_vehicles())
def test_the_form_of_every_library_vehicle_fits_the_requests_of_its_page(client, name):
    form = page_load(client)
    status, body = form.action("library", library=name)
    assert_answered(status, body)
    assert f"library vehicle {name}" in form.render(body["response"]["vehicle-store"]["data"])
    # every field as rendered, sent back with an edit of one: the request is read and the edit applied alone
    status, body = form.action("edit", edit=("general.mass", "1234"))
    text = assert_answered(status, body)
    assert "applied: general.mass" in text and " and " not in body["response"]["vehicle-note"]["children"]["props"][
        "children"]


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
