"""mapper.importers: convert public RGB-D datasets to contract logs (`mapper import {tum,replica} SRC --out LOG`).

import_tum(src_dir, out)      TUM RGB-D sequence folder (rgb.txt, depth.txt, groundtruth.txt)
import_replica(src_dir, out)  NICE-SLAM / SplaTAM Replica scene folder (results/, traj.txt, cam_params.json)
import_rosbag1(bag, out)      ROS 1 .bag (rosbags): the same topics as a ROS 2 MCAP, read by the one ingest

Both write through mapper.ingest.LogWriter (atomic) and return an ImportResult; a bad folder raises
DatasetError (an InputError: the CLI exits 2) naming the missing or malformed file.
"""
from __future__ import annotations


from ._replica import REPLICA_INTRINSICS, import_replica, replica_intrinsics
from ._rosbag1 import Rosbag1Result, import_rosbag1
from ._tum import TUM_INTRINSICS, ImportResult, import_tum, tum_intrinsics

__all__ = ["import_tum", "import_replica", "import_rosbag1", "ImportResult", "Rosbag1Result", "tum_intrinsics",
           "replica_intrinsics", "TUM_INTRINSICS", "REPLICA_INTRINSICS"]
