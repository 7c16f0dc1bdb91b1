"""Odd files uploaded to the road (driver screen) and tire screens: each is answered at its field with why it
was not loaded (binary, UTF-16, nested past the parser's stack), in a message of bounded length, and a file as
editors save it (a byte-order mark, Windows line ends) is read.

In process through Flask's test client; the vehicle screen's uploads are in test_app_form_requests.py.
"""

from __future__ import annotations

import base64
import json

import pytest

pytest.importorskip("dash", reason="dash is not installed")

from vdlab.app import jobs, limits  # noqa: E402
from vdlab.app.main import create_app  # noqa: E402

from dash_requests import DashClient  # noqa: E402  (tests/app is on the path of its own tests)
from test_app_form_requests import LIBRARY, TIRE_FILE, TRACEBACK_MARKS  # noqa: E402

ROAD_FILE = next((LIBRARY / "roads").glob("*.toml"))
ROAD_NAME = {"key": "road.name", "type": "cl"}
SCREENS = {  # screen -> (output key of its upload callback, outputs, suffix, a good file)
    "road": ('..{"key":"road\\u002ename"', [(ROAD_NAME, "options"), (ROAD_NAME, "value"),
                                            ("road-upload-message", "children")], ".toml", ROAD_FILE),
    "tire": ("..tire-source.options", [("tire-source", "options"), ("tire-source", "value"),
                                       ("tire-message", "children")], ".tir", TIRE_FILE),
}
ODD = {"binary": (bytes(range(256)) * 4, ("binary", "not UTF-8")), "utf16": ("x = 1\n".encode("utf-16"), ("UTF-16",
       "not UTF-8")), "nested": (b"a = " + b"[" * 5000 + b"]" * 5000, ("nested more than", "A: value"))}


@pytest.fixture(scope="module")
def client():
    app = create_app(queue=jobs.JobQueue(workers=1))
    yield DashClient(flask_client=app.server.test_client())
    app.vdlab_queue.shutdown()


def upload(client, sid, screen, raw, name):
    key, outputs, _, _ = SCREENS[screen]
    url = "data:application/octet-stream;base64," + base64.b64encode(raw).decode()
    status, body = client.call(key, inputs=[(f"{screen}-upload", "contents", url)],
                               state=[(f"{screen}-upload", "filename", name), ("session-id", "data", sid)],
                               outputs=outputs)
    assert status == 200, (status, str(body)[:300])
    text = json.dumps(body, ensure_ascii=False)
    assert not any(mark in text for mark in TRACEBACK_MARKS), text[:500]
    return text


@pytest.mark.parametrize("screen", list(SCREENS))
def test_an_odd_file_is_not_loaded_and_says_why_in_a_short_message(client, screen):
    sid, _ = client.session()
    suffix = SCREENS[screen][2]
    for case, (raw, reasons) in ODD.items():
        text = upload(client, sid, screen, raw, f"odd{suffix}")
        assert "not loaded" in text and any(r in text for r in reasons), (case, text[:400])
        longest = max(len(json.dumps(v, ensure_ascii=False)) for v in json.loads(text)["response"].values())
        # each message at most MAX_MESSAGE_CHARS plus its "... (N characters)" tail and the JSON around it
        assert longest < limits.MAX_MESSAGE_CHARS + 400, (case, longest)
    good = SCREENS[screen][3].read_bytes().replace(b"\r\n", b"\n")
    for case, raw in (("bom", b"\xef\xbb\xbf" + good), ("crlf", good.replace(b"\n", b"\r\n"))):
        assert f"loaded good{suffix}" in upload(client, sid, screen, raw, f"good{suffix}"), case
