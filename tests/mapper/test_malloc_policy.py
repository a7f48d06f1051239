"""`import mapper` keeps freed heap blocks (glibc): a mapping step's buffers, freed and allocated again every step,
are not handed back to the OS and page-faulted in again (issue 21's allocation churn). Counted in page faults."""
import os
import platform
import subprocess
import sys

import pytest

# Two 3.2 MB buffers and their product per "step", as a mapping step's temporaries: minor page faults per step.
STEPS = """
import resource, sys
{imp}
import numpy as np
def step():
    a = np.ones(800_000, np.float32); b = np.ones(800_000, np.float32); return float((a * b)[0])
step()
r0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(20):
    step()
print((resource.getrusage(resource.RUSAGE_SELF).ru_minflt - r0) / 20)
"""

pytestmark = pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc",
                                reason="the policy is glibc's mallopt")


def _faults_per_step(imp: str, env_extra: dict[str, str] | None = None) -> float:
    env = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_") and k != "GLIBC_TUNABLES"}
    r = subprocess.run([sys.executable, "-c", STEPS.format(imp=imp)], capture_output=True, text=True,
                       env=env | (env_extra or {}), timeout=120)
    assert r.returncode == 0, r.stderr
    return float(r.stdout.strip().splitlines()[-1])


def test_import_mapper_stops_the_refaulting_of_freed_buffers():
    without = _faults_per_step("")
    with_mapper = _faults_per_step("import mapper; assert mapper._MALLOC_KEEPS_FREED")
    assert without > 500          # glibc's default: each step's 9.6 MB come back from the OS page by page
    assert with_mapper < 10


def test_a_users_own_malloc_setting_wins():
    faults = _faults_per_step("import mapper; assert not mapper._MALLOC_KEEPS_FREED",
                              {"MALLOC_TRIM_THRESHOLD_": "131072"})
    assert faults > 500
