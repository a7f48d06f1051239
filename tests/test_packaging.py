"""What a user of the installed package sees: `--version` on every command, and typed packages (PEP 561)."""
from __future__ import annotations

import subprocess
import sys
import tomllib
from importlib.metadata import version
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("command", ["mapper", "mapstore", "queryd"])
def test_every_command_has_version(command):
    r = subprocess.run([sys.executable, "-m", f"{command}.cli", "--version"], capture_output=True, text=True,
                       cwd=REPO, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"{command} (goslam) {version('goslam')}"


def test_every_package_ships_py_typed():
    meta = tomllib.loads((REPO / "pyproject.toml").read_text())
    packages = [p.rstrip("*") for p in meta["tool"]["setuptools"]["packages"]["find"]["include"]]
    assert packages
    for name in packages:
        assert (REPO / name / "py.typed").is_file(), f"{name}/py.typed is missing"
    assert "py.typed" in meta["tool"]["setuptools"]["package-data"]["*"]
