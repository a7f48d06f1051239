"""`make bench`: every benchmark in its default (short) mode, one after the other; each writes its RESULTS.md section.

Full runs are per benchmark (`python -m bench.bench_slam --full`, ...): see each module's --help.
"""
from __future__ import annotations

import subprocess
import sys
import time

BENCHES = [
    ("bench.bench_ingest", []),
    ("bench.bench_driver_geometry", ["--frames", "36", "--ate"]),
    ("bench.bench_sim", []),
    ("bench.bench_mapstore", []),
    ("bench.bench_foxglove", []),
    ("bench.bench_raster", ["--quick"]),
    ("bench.bench_raster_native", ["--quick"]),
    ("bench.bench_slam", []),
    ("bench.bench_align", []),
    ("bench.bench_objects", []),
    ("bench.bench_planner", []),
    ("bench.bench_queryd", ["--quick"]),
    ("bench.bench_paraphrase", []),
    ("bench.bench_paraphrase_blind", []),
    ("bench.bench_paraphrase_blind4", []),
    ("bench.bench_hardening", []),
    ("bench.bench_damaged_logs", []),
    ("bench.bench_segment", []),
    ("bench.bench_kf_resolution", []),
    # The 300-frame loop of both rooms (office tuned the rules, bedroom held back), before/after the rules: four
    # builds, two at a time (about 15 min at the s/frame RESULTS.md records); the 600-frame `hard` setting is the
    # full run's (--settings loop300,hard, about an hour).
    ("bench.bench_kf_quality", ["--settings", "loop300"]),
]
# Not here, on purpose:
# - bench.bench_loop: what it measures needs long revisiting logs (1000-frame laps in two rooms, with and without
#   loop closure: hours on this machine); a log short enough for `make bench` is one lap, which has no loop to close.
# - bench.bench_speed: a side-by-side comparison against a second, built checkout (`--baseline DIR`, required);
#   `make bench` has no baseline to compare with.


def main() -> int:
    failed = []
    for module, args in BENCHES:
        t0 = time.perf_counter()
        print(f"== {module} {' '.join(args)}", flush=True)
        rc = subprocess.call([sys.executable, "-m", module, *args])
        print(f"== {module}: exit {rc} in {time.perf_counter() - t0:.0f} s", flush=True)
        if rc:
            failed.append(module)
    if failed:
        print("failed: " + ", ".join(failed), file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
