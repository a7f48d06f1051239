"""One exit-code rule for the three CLIs (schemas.report_error): 0 ok, 2 bad input, 1 internal, one line on stderr."""
from __future__ import annotations

import pytest

import mapper.cli
import mapstore.cli
import queryd.cli
from mapper import InputError, MapperError
from mapstore import CorruptMapError
from planner import PlannerError, PlannerInputError
from queryd import BadRequestError
from schemas import EXIT_BAD_INPUT, EXIT_INTERNAL, exit_code

CLIS = {
    "mapper": (mapper.cli, ["info", "LOG"], ("_cmd_info", None)),
    "mapstore": (mapstore.cli, ["inspect", "MAP"], ("_run", None)),
    "queryd": (queryd.cli, ["eval", "MAP", "--log", "LOG"], ("run_eval", None)),
}


def _raise(exc):
    def fn(*_a, **_k):
        raise exc
    return fn


@pytest.mark.parametrize("cli_name", sorted(CLIS))
@pytest.mark.parametrize("exc, code, says", [
    (InputError("log x: bad"), 2, "error: log x: bad"),
    (CorruptMapError("map.sqlite", "hash mismatch"), 2, "error: map.sqlite: hash mismatch"),
    (PlannerInputError("start", "outside the map"), 2, "error: start: outside the map"),
    (BadRequestError("text is empty"), 2, "error: bad request: text is empty"),
    (MapperError("the rasterizer ran out of memory"), 1, "internal error: the rasterizer ran out of memory"),
    (PlannerError("OMPL crashed"), 1, "internal error: OMPL crashed"),
    (RuntimeError("a bug\nover two lines"), 1, "internal error: RuntimeError: a bug over two lines"),
    (KeyboardInterrupt(), 130, "interrupted"),
])
def test_every_cli_maps_an_error_to_the_same_exit_code(cli_name, exc, code, says, monkeypatch, capsys):
    module, argv, (attr, _) = CLIS[cli_name]
    monkeypatch.setattr(module, attr, _raise(exc))
    if cli_name == "mapper":
        monkeypatch.setitem(module._COMMANDS, "info", _raise(exc))
    monkeypatch.delenv("GOSLAM_DEBUG", raising=False)
    rc = module.main(argv)
    err = capsys.readouterr().err
    assert rc == code
    assert err == f"{cli_name} {argv[0]}: {says}\n"     # one line, no traceback


def test_exit_code_rule():
    assert exit_code(None) == 0
    assert exit_code(InputError("x")) == EXIT_BAD_INPUT == exit_code(PlannerInputError("a", "b"))
    assert exit_code(ValueError("x")) == EXIT_INTERNAL == exit_code(MapperError("x"))
    assert exit_code(SystemExit(2)) == 2 and exit_code(SystemExit(None)) == 0


def test_a_real_bad_input_exits_2_from_each_cli(tmp_path, capsys):
    missing = tmp_path / "missing"
    assert mapper.cli.main(["info", str(missing)]) == 2
    assert mapstore.cli.main(["inspect", str(missing)]) == 2
    assert queryd.cli.main(["eval", str(missing), "--log", str(missing)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 3 and all(": error: " in line and str(missing) in line for line in lines)


def test_a_bug_shows_its_traceback_with_goslam_debug(monkeypatch, capsys):
    monkeypatch.setitem(mapper.cli._COMMANDS, "info", _raise(ZeroDivisionError("boom")))
    monkeypatch.setenv("GOSLAM_DEBUG", "1")
    assert mapper.cli.main(["info", "x"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and err.endswith("mapper info: internal error: ZeroDivisionError: boom\n")
