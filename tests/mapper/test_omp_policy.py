"""`import mapper` sets OpenMP's passive wait policy, which only works before torch loads: a script that imports
torch first is told so instead of silently building ~3x slower."""
import os
import subprocess
import sys

import pytest

CODE = "import torch, mapper, os; print(os.environ.get('OMP_WAIT_POLICY'))"


def _run(env_extra: dict[str, str]) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"} | env_extra
    return subprocess.run([sys.executable, "-W", "always", "-c", CODE], capture_output=True, text=True, env=env,
                          timeout=120)


def test_torch_first_warns_with_the_fix():
    r = _run({})
    assert r.returncode == 0, r.stderr
    assert "RuntimeWarning" in r.stderr and "OMP_WAIT_POLICY=PASSIVE" in r.stderr


@pytest.mark.parametrize("value", ["PASSIVE", "ACTIVE"])
def test_a_users_own_policy_is_kept_and_not_warned_about(value):
    r = _run({"OMP_WAIT_POLICY": value})
    assert r.returncode == 0, r.stderr
    assert "OMP_WAIT_POLICY" not in r.stderr and r.stdout.strip() == value


def test_mapper_first_sets_passive_quietly():
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    r = subprocess.run([sys.executable, "-W", "always", "-c",
                        "import mapper, torch, os; print(os.environ['OMP_WAIT_POLICY'])"],
                       capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0 and "RuntimeWarning" not in r.stderr and r.stdout.strip() == "PASSIVE"
