"""Callback requests as the Dash renderer sends them, for forging them in tests.

:class:`DashClient` talks to an app by plain HTTP (a server on loopback) or
through Flask's test client (in the same process). ``call(output, inputs,
state, outputs)`` posts to ``/_dash-update-component`` the body the renderer
would send for the callback whose output key starts with ``output``: each
input or state is ``(id, property, value)``, or a list of those for a
pattern-matching ``ALL`` dependency; ``outputs`` likewise lists the output
ids (``ALL`` outputs as lists of ids).
"""

from __future__ import annotations

import http.cookiejar
import json
import urllib.error
import urllib.request
from typing import Any


def find(layout: Any, component_id: Any) -> dict | None:
    """The props of the component ``component_id`` in a ``/_dash-layout`` JSON tree."""
    stack = [layout]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            props = node.get("props")
            if isinstance(props, dict) and props.get("id") == component_id:
                return props
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)
    return None


def ids_of(layout: Any, kind: str) -> list[dict]:
    """Every dict id of type ``kind`` in a layout tree (the concrete ids an ``ALL`` dependency matches)."""
    out, stack = [], [layout]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            props = node.get("props")
            if isinstance(props, dict) and isinstance(props.get("id"), dict) and props["id"].get("type") == kind:
                out.append(props["id"])
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)
    return out


def _item(entry):
    if isinstance(entry, list):
        return [_item(e) for e in entry]
    cid, prop, *value = entry
    out = {"id": cid, "property": prop}
    if value:
        out["value"] = value[0]
    return out


def _key(cid) -> str:
    return json.dumps(cid, sort_keys=True, separators=(",", ":")) if isinstance(cid, dict) else cid


class DashClient:
    """Callback requests to one app: ``base`` URL over HTTP, or ``flask_client`` in process.

    Like a browser, a client keeps the cookies the server sets (the session's), in ``cookies``."""

    def __init__(self, base: str | None = None, flask_client=None, timeout: float = 30.0, headers=None):
        self.base, self.flask, self.timeout = base, flask_client, timeout
        self.headers = dict(headers or {})
        self._deps = None
        self.cookies = http.cookiejar.CookieJar()
        self._opener = urllib.request.build_opener(urllib.request.HTTPCookieProcessor(self.cookies))

    # -- transport ----------------------------------------------------------------------
    def request(self, method: str, path: str, body: Any = None, headers=None) -> tuple[int, str]:
        status, data = self.request_bytes(method, path, body, headers)
        return status, data.decode()

    def request_bytes(self, method: str, path: str, body: Any = None, headers=None) -> tuple[int, bytes]:
        data = None if body is None else (body if isinstance(body, bytes) else json.dumps(body).encode())
        head = {**self.headers, **(headers or {})}
        if data is not None:
            head.setdefault("Content-Type", "application/json")
        if self.flask is not None:
            response = self.flask.open(path, method=method, data=data, headers=head)
            return response.status_code, response.get_data()
        req = urllib.request.Request(self.base.rstrip("/") + path, data=data, method=method, headers=head)
        try:
            with self._opener.open(req, timeout=self.timeout) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as exc:
            return exc.code, exc.read()

    def layout(self) -> dict:
        status, text = self.request("GET", "/_dash-layout")
        assert status == 200, text[:500]
        return json.loads(text)

    def session(self) -> tuple[str, dict]:
        """A new page load: (its session id, its layout)."""
        layout = self.layout()
        return find(layout, "session-id")["data"], layout

    def dependency(self, output: str) -> dict:
        if self._deps is None:
            status, text = self.request("GET", "/_dash-dependencies")
            assert status == 200, text[:500]
            self._deps = json.loads(text)
        found = [d for d in self._deps if d["output"] == output] or \
            [d for d in self._deps if d["output"].startswith(output)]
        assert len(found) == 1, f"{len(found)} callbacks with an output starting {output!r}"
        return found[0]

    # -- callbacks ----------------------------------------------------------------------
    def call(self, output: str, inputs: list, state: list = (), outputs: list = (),
             changed: list[str] | None = None) -> tuple[int, Any]:
        """Post one callback request; returns (status, decoded JSON or text)."""
        dep = self.dependency(output)
        inputs_list = [_item(e) for e in inputs]
        if changed is None:
            first = inputs_list[0][0] if isinstance(inputs_list[0], list) and inputs_list[0] else inputs_list[0]
            changed = [f"{_key(first['id'])}.{first['property']}"] if isinstance(first, dict) else []
        multi = dep["output"].startswith("..")  # one output: the renderer sends it alone, not in a list
        body = {"output": dep["output"], "outputs": [_item(e) for e in outputs] if multi else _item(outputs[0]),
                "inputs": inputs_list,
                "state": [_item(e) for e in state], "changedPropIds": changed}
        status, text = self.request("POST", "/_dash-update-component", body)
        try:
            return status, json.loads(text)
        except ValueError:
            return status, text
