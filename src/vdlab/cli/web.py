"""``vdlab app``: start the local web app with the default vehicle loaded.

Mount on the main command line with ``app.command("app")(app_cmd)``.
"""

from __future__ import annotations

import typer

__all__ = ["app_cmd", "main"]


def app_cmd(host: str = typer.Option("127.0.0.1", "--host", help="address to bind (default: this machine only)"),
            port: int = typer.Option(8050, "--port", help="port to listen on"),
            workers: int = typer.Option(None, "--workers", help="simulation worker processes (default: one per "
                                        "core)"),
            store: str = typer.Option(None, "--store", help="folder of the session store (default: $VDLAB_STORE, "
                                      "else ~/.local/share/vdlab/app)"),
            token: str = typer.Option(None, "--token", help="token every request must carry (default: none on "
                                      "loopback; bound to another address, a new one, printed in the address)"),
            allow_host: list[str] = typer.Option([], "--allow-host", help="a further name the server answers to "
                                                 "(e.g. this machine's DNS name); repeatable"),
            assignment: str = typer.Option(None, "--assignment", help="an assignment file: serve it to one student "
                                           "(with --student): their variant, only its editable inputs, the "
                                           "questions, and an export for submission"),
            student: str = typer.Option(None, "--student", help="the student's id from the assignment's roster")):
    """Start the vdlab web app and print its address.

    On loopback (the default) only this machine reaches it. Bound to another address the app asks for a
    token (given with --token, else made and printed as http://host:port/?token=...), and it answers only
    requests naming the bound address or an --allow-host name in their Host header.

    Each browser's work (vehicle, maneuver, runs) is kept in a session named by a cookie and stored on disk
    (--store), so it survives a reload and a restart of the server. A port already taken is refused before
    the server starts, naming a free one.
    """
    try:
        from vdlab.app.main import serve
    except ImportError as exc:  # dash is an optional dependency
        typer.echo(f"the web app needs dash ({exc}); install it with: pip install dash", err=True)
        raise typer.Exit(2)
    if not 0 < port < 65536:
        typer.echo(f"--port: got {port}, expected 1 to 65535", err=True)
        raise typer.Exit(2)
    from vdlab.app.limits import MAX_WORKERS

    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        typer.echo(f"--workers: got {workers}, expected 1 to {MAX_WORKERS}", err=True)
        raise typer.Exit(2)
    from vdlab.errors import InputError

    try:
        mode = None
        if assignment is not None or student is not None:
            from vdlab.app.assignment_screen import load_mode
            from vdlab.errors import Problem

            if assignment is None or student is None:
                raise InputError([Problem("--assignment" if assignment is None else "--student",
                                          "the assignment mode needs both --assignment FILE and --student ID")])
            mode = load_mode(assignment, student)
        serve(host=host, port=port, workers=workers, token=token, allowed_hosts=allow_host, store=store,
              assignment=mode)
    except InputError as exc:
        typer.echo(f"vdlab app: {exc}", err=True)
        raise typer.Exit(2)


def main() -> None:  # pragma: no cover - python -m vdlab.app
    typer.run(app_cmd)
