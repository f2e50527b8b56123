"""MD3xx: the skeleton (md5mesh joints, md5anim hierarchy and orientations)."""

MODULES = (
    "root_not_first",
    "parent_after_child",
    "parent_out_of_range",
    "multiple_root_joints",
    "duplicate_joint_name",
    "invalid_quaternion",
    "empty_joint_name",
)
