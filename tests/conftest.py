"""Suite-wide hooks."""
from __future__ import annotations

import os
import sys

# Test modules import torch before mapper: the passive OpenMP wait policy `import mapper` sets would come too late.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

_exit_status = 0


def pytest_sessionfinish(session, exitstatus):
    global _exit_status
    _exit_status = int(exitstatus)


def pytest_unconfigure(config):
    # OMPL's nanobind bindings print hundreds of "leaked ..." lines at interpreter teardown, after pytest's summary.
    # Nothing is left to finalise by then, so leave before the teardown: the summary stays the last line.
    if "ompl" in sys.modules:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_exit_status)
