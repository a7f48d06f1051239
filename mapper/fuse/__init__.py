"""mapper.fuse: per-keyframe 2D detections -> consistent 3D objects with stable ids, and an object id per Gaussian.

Pipeline (see ObjectFuser):
1. add_keyframe: each detection mask is eroded, cleared of depth discontinuities, subsampled, back-projected with
   depth and pose into world points, cleaned by statistical outlier removal and by keeping the main 26-connected
   voxel components; the points become surface cells (surface_voxel_m) and association voxels (voxel_m).
   Detections associate one-to-one (greedy, best first) with existing objects of a compatible label (equal, or
   embedding cosine >= label_similarity_min when an embedder is given) by voxel overlap of the smaller set
   (1-voxel tolerance) or AABB overlap; a simulator instance_id only breaks ties. A compact low-resolution uint16
   label image of object candidates plus a float16 depth image is kept per keyframe (memory: mapper.fuse._votes).
2. finalize: same-label objects that overlap strongly merge (unless detected separately in the same keyframes),
   tiny objects and one-off detections (single keyframe, not large) are dropped, ids are renumbered 1..M in order
   of first detection. Each Gaussian is projected into every keyframe; where it passes the depth test it votes for
   the label under it; the majority object with >= min_vote_share of its visible keyframes wins. Undecided
   Gaussians near an object's fused surface points (KD-tree, surface_radius_m) take that id. Boxes are
   percentile boxes of the Gaussians carrying the id, axis-aligned in world.

    fuser = ObjectFuser(intrinsics, config=FuseConfig())
    for kf in keyframes: fuser.add_keyframe(kf.id, detections, depth_m, world_from_camera)
    result = fuser.finalize(splats.means)       # FusionResult(objects, observations, splat_object_ids, votes, stats)

or `fuse_objects(keyframes=[(id, detections, depth_m, world_from_camera), ...], splat_means=, intrinsics=, config=)`.
"""
from ._fuser import ObjectFuser, fuse_objects
from ._types import FuseConfig, FusedObject, FusedObservation, FuseError, FuseInputError, FusionResult, SplatVotes

__all__ = [
    "FuseConfig",
    "FuseError",
    "FuseInputError",
    "FusedObject",
    "FusedObservation",
    "FusionResult",
    "ObjectFuser",
    "SplatVotes",
    "fuse_objects",
]
