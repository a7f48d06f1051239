"""mapper.importers: convert public RGB-D datasets to contract logs (`mapper import {tum,replica} SRC --out LOG`).

import_tum(src_dir, out)      TUM RGB-D sequence folder (rgb.txt, depth.txt, groundtruth.txt)
import_replica(src_dir, out)  NICE-SLAM / SplaTAM Replica scene folder (results/, traj.txt, cam_params.json)

Both write through mapper.ingest.LogWriter (atomic) and return an ImportResult; a bad folder raises
DatasetError (an InputError: the CLI exits 2) naming the missing or malformed file.
"""
from __future__ import annotations

import json
import sys

from ._replica import REPLICA_INTRINSICS, import_replica, replica_intrinsics
from ._tum import TUM_INTRINSICS, ImportResult, import_tum, tum_intrinsics

__all__ = ["import_tum", "import_replica", "run_import", "ImportResult", "tum_intrinsics", "replica_intrinsics",
           "TUM_INTRINSICS", "REPLICA_INTRINSICS"]


def run_import(args) -> int:
    """CLI entry: args.format ('tum' | 'replica'), args.src_dir, args.out."""
    fn = {"tum": import_tum, "replica": import_replica}[args.format]
    res = fn(args.src_dir, args.out)
    summary = {"out": str(res.out), "frames": res.frame_count, "posed_frames": res.posed_frame_count,
               "skipped": res.skipped, "intrinsics": res.intrinsics.to_dict(),
               "intrinsics_source": res.intrinsics_source}
    if getattr(args, "json", False):
        print(json.dumps(summary))
    else:
        print(f"wrote {res.out}: {res.frame_count} frames ({res.posed_frame_count} with poses, {res.skipped} skipped), "
              f"intrinsics from {res.intrinsics_source}", file=sys.stderr)
    return 0
