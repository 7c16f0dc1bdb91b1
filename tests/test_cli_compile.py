"""`vdlab compile`: compiles (or loads) the model ahead of a first run, and says which it did."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from vdlab.cli import app

runner = CliRunner()


@pytest.mark.parametrize("on_disk", [True, False])
def test_compile_loads_or_compiles_the_model_and_says_which(monkeypatch, on_disk):
    import vdlab.jit

    monkeypatch.setattr(vdlab.jit, "run_loop_cached", lambda: on_disk)
    res = runner.invoke(app, ["compile"])
    assert res.exit_code == 0, res.output
    assert ("already compiled: loaded" if on_disk else "compiled and cached") in res.stdout
    assert res.stderr.count("compiling the model: the first run after an install") == (0 if on_disk else 1)


def test_after_compile_the_compiled_run_loop_is_on_disk():
    assert runner.invoke(app, ["compile"]).exit_code == 0
    from vdlab.jit import run_loop_cached

    assert run_loop_cached()
