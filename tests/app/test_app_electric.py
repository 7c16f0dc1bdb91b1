"""The app's vehicle editor takes the electric library car: the library pick loads it, its [electric_drive]
fields (derived from the schema) show its values and take edits in their units, a wrong value is refused at
its field, and the session's vehicle runs. Callbacks through Flask's test client; one short run (about 3 s
with the model's compile cache)."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("dash", reason="dash is not installed")

import vdlab
from vdlab.app import jobs, vehicle_data
from vdlab.app.main import create_app
from vdlab.maneuvers import OpenLoop

from app_server import stand_in  # noqa: E402  (tests/app is on the path of its own tests)
from dash_requests import DashClient  # noqa: E402


@pytest.fixture(scope="module")
def app():
    app = create_app(simulate=stand_in, queue=jobs.JobQueue(workers=1))
    yield app
    app.vdlab_queue.shutdown()


def _vehicle_call(client, sid, library=None, fields=()):
    # the vehicle form's callback as the renderer sends it: a library pick, or edits of parameter fields
    fields = list(fields)
    changed = "vehicle-library.value" if library else \
        json.dumps({"path": fields[0][0], "type": "param"}, sort_keys=True, separators=(",", ":")) + ".value"
    return client.call(
        "..vehicle-store.data",
        inputs=[("vehicle-library", "value", library), ("vehicle-upload-check", "data", None),
                ("vehicle-apply", "n_clicks", None), ("vehicle-confirm", "submit_n_clicks", None),
                [({"path": p, "type": "param"}, "value", v) for p, v in fields], []],
        state=[("vehicle-upload", "contents", None), ("vehicle-upload", "filename", None),
               ("session-id", "data", sid), ("vehicle-store", "data", None)],
        outputs=[("vehicle-store", "data"), [({"path": p, "type": "param-error"}, "children") for p, _ in fields], [],
                 ("vehicle-errors", "children"), ("vehicle-confirm", "displayed"), ("vehicle-confirm", "message"),
                 ("vehicle-upload", "contents"), ("vehicle-note", "children")],
        changed=[changed])


def test_the_electric_car_loads_edits_and_runs(app):
    client = DashClient(flask_client=app.server.test_client())
    sid, layout = client.session()
    assert "compact_electric" in json.dumps(layout)  # offered in the library dropdown
    session = app.vdlab_sessions.get(sid)
    status, body = _vehicle_call(client, sid, library="compact_electric")
    assert status == 200 and body["response"]["vehicle-store"]["data"]["name"] == "compact_electric"
    assert session.vehicle.data.electric_drive is not None and session.vehicle.data.engine is None
    status, body = _vehicle_call(client, sid, fields=[("electric_drive.peak_power", "120 kW")])
    assert status == 200 and session.vehicle.get("electric_drive.peak_power") == pytest.approx(120e3)
    status, body = _vehicle_call(client, sid, fields=[("electric_drive.reduction_ratio", "0.5")])
    assert "reduction_ratio" in json.dumps(body["response"])  # refused at its field: a ratio above 1 expected
    assert session.vehicle.get("electric_drive.reduction_ratio") == pytest.approx(11.53)
    form = json.dumps(vehicle_data._status(session.vehicle), default=str)
    assert "compact_electric" in form
    run = vdlab.simulate(session.vehicle, OpenLoop(throttle=1.0, duration=1.0, initial_speed=0.0, initial_gear=1,
                                                   name="start"))
    # 120 kW / 310 N m: the base speed rises beyond the first second's motor speeds, peak torque throughout
    assert run.df["motor_torque_rear"].iloc[-1] == pytest.approx(310.0, rel=1e-9)
