"""Rigged characters: skeletons, poses, forward kinematics, linear blend skinning, poses files."""

from .animation import sample_animation, sample_channel
from .bones import bone_positions, tail_offsets
from .character import Character, SkinnedPrimitive, lbs, load_character
from .poses import MAX_REFERENCE_POSES, PosesFile, PoseSpec, ReferencePose, load_poses
from .skeleton import Pose, Skeleton, expression_cycle, mix_poses
from .wrinkle_rig import WrinkleRig

__all__ = [
    "MAX_REFERENCE_POSES",
    "Character",
    "Pose",
    "PoseSpec",
    "PosesFile",
    "ReferencePose",
    "Skeleton",
    "SkinnedPrimitive",
    "WrinkleRig",
    "bone_positions",
    "expression_cycle",
    "lbs",
    "load_character",
    "load_poses",
    "mix_poses",
    "sample_animation",
    "sample_channel",
    "tail_offsets",
]
