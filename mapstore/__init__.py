"""mapstore: the durable on-disk goslam map (see docs/ARCHITECTURE.md)."""
from ._camera import Intrinsics, backproject, invert_pose, matrix_to_quat, pose_from_quat_trans, quat_to_matrix

__all__ = ["Intrinsics", "backproject", "invert_pose", "matrix_to_quat", "pose_from_quat_trans", "quat_to_matrix"]
