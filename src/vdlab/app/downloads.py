"""Downloads of a tab's results, served by a Flask route that streams the file (never a JSON payload).

``GET /results/<job id>.<csv|mat>?session=<session id>`` writes the finished
run ``job id`` with :meth:`Result.to_csv` or :meth:`Result.to_mat` into a
temporary folder and streams it in chunks of :data:`CHUNK_BYTES`, then
removes the folder. The request passes the server's access checks like every
other (:mod:`vdlab.app.access`: Host header, token), and the session id must
be an open tab's (:mod:`vdlab.app.sessions`) that owns the run: a tab
downloads its own results only, and an unknown run or session gets 404 (the
same answer for both, so that the route tells nothing about other tabs).
"""

from __future__ import annotations

import re
import shutil
import tempfile
from pathlib import Path
from urllib.parse import urlencode

from vdlab.app import files

ROUTE = "/results/<job_id>.<fmt>"
FORMATS = {"csv": "text/csv; charset=utf-8", "mat": "application/octet-stream"}
CHUNK_BYTES = 1 << 20
_JOB_ID = re.compile(r"^[A-Za-z0-9_-]{1,40}$")


def url(app, job_id: str, fmt: str, session_id: str) -> str:
    """The address of a download (relative to the app's own path prefix)."""
    return app.get_relative_path(f"/results/{job_id}.{fmt}") + "?" + urlencode({"session": session_id})


def format_problem(fmt: str) -> str | None:
    """Why results cannot be written as ``fmt`` on this server, or None (MAT files need scipy)."""
    if fmt not in FORMATS:
        return f"got the format {fmt!r}, expected one of {', '.join(FORMATS)}"
    if fmt == "mat":
        try:
            import scipy.io  # noqa: F401
        except ImportError:
            return "MAT files need scipy, which is not installed on this server (CSV works)"
    return None


def _chunks(path: Path, folder: str):
    try:
        with open(path, "rb") as f:
            while chunk := f.read(CHUNK_BYTES):
                yield chunk
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def register(app, queue, sessions) -> None:
    """Add the download route to the Dash app's Flask server."""
    from flask import Response, request

    def text(message: str, status: int):
        return Response(message, status=status, mimetype="text/plain")

    @app.server.route(ROUTE)
    def result_file(job_id: str, fmt: str):
        session = sessions.get(request.args.get("session"))
        job = queue.get(job_id, session.id) if session is not None and _JOB_ID.match(job_id) else None
        if job is None or job.kind != "run" or job.result is None:
            return text("404: no finished run of this tab by that name (reload the Outputs screen)", 404)
        why = format_problem(fmt)
        if why is not None:
            return text(f"400: {why}", 400)
        folder = tempfile.mkdtemp(prefix="vdlab-download-")
        path = Path(folder) / f"{job.id}.{fmt}"
        try:
            getattr(job.result, f"to_{fmt}")(path)
        except Exception as exc:  # a result that cannot be written: say why, keep nothing
            shutil.rmtree(folder, ignore_errors=True)
            return text(files.scrub(f"500: could not write {fmt.upper()}: {type(exc).__name__}: {exc}"), 500)
        headers = {"Content-Disposition": f'attachment; filename="{path.name}"',
                   "Content-Length": str(path.stat().st_size), "Cache-Control": "no-store"}
        return Response(_chunks(path, folder), mimetype=FORMATS[fmt], headers=headers, direct_passthrough=True)
