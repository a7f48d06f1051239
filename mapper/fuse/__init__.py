"""mapper.fuse: per-keyframe 2D detections -> consistent 3D objects with stable ids, and an object id per Gaussian.

Pipeline (see ObjectFuser):
1. add_keyframe: each detection mask loses the border band of its thick parts (thin parts such as poles stay),
   pixels behind a depth discontinuity (bleed onto background, flying pixels) and invalid depth; the rest is
   subsampled, back-projected with depth and pose into world points, cleaned by statistical outlier removal and by
   keeping the main voxel components; the points become surface cells (surface_voxel_m) and association voxels
   (voxel_m). Detections associate one-to-one (greedy, best first) with existing objects of a compatible label
   (equal, or embedding cosine >= label_similarity_min when an embedder is given) by voxel overlap of the smaller
   set (1-voxel tolerance) or AABB overlap; a simulator instance_id only breaks ties. Per keyframe a compact
   low-resolution uint16 label image of object candidates plus a float16 depth image is kept.
2. finalize: same-label objects merge when they overlap strongly, or when the keyframes that detected one of them
   painted the other's visible points with its mask (parts seen in different keyframes); never when they were
   detected separately in the same keyframes. Tiny objects and one-off detections (one keyframe, not large) are
   dropped; ids are renumbered 1..M in order of first detection. Each Gaussian is projected into every keyframe;
   where it passes the depth test (|z - depth| < tolerance) it votes for the label under it; the majority object
   with >= min_vote_share of its visible keyframes wins; votes far from the object's fused surface are withdrawn.
   Undecided Gaussians near an object's fused surface points (KD-tree, surface_radius_m) take that id.
   Boxes are percentile boxes of the object's fused surface points (isolated strays dropped), axis-aligned in world.
   FusionResult.votes (SplatVotes) says, per Gaussian, how many keyframes saw it, its best object and votes, its
   background votes and where its id came from.

Memory: 4 bytes per vote-image pixel (<= 240 px wide by default: 173 KB per 240x180 keyframe, 26 MB for 150
keyframes); each object holds one centroid per 2 cm surface cell; finalize holds O(N) arrays plus sparse
(Gaussian, object) vote pairs (~280 MB peak traced for 500k Gaussians x 60 keyframes). Full masks are never kept.

    fuser = ObjectFuser(intrinsics, config=FuseConfig())
    for kf in keyframes: fuser.add_keyframe(kf.id, detections, depth_m, world_from_camera)
    result = fuser.finalize(splats.means)       # FusionResult(objects, observations, splat_object_ids, votes, stats)

or `fuse_objects(keyframes=[(id, detections, depth_m, world_from_camera), ...], splat_means=, intrinsics=, config=)`.
"""
from ._amodal import AmodalConfig, View, complete_boxes, floor_height, observed_points
from ._fuser import ObjectFuser, fuse_objects
from ._types import FuseConfig, FusedObject, FusedObservation, FuseError, FuseInputError, FusionResult, SplatVotes

__all__ = [
    "AmodalConfig", "View", "complete_boxes", "floor_height", "observed_points",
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
