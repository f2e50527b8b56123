"""MD1xx header values, MD2xx declared counts and record numbering."""

MODULES = (
    "unsupported_version",
    "missing_commandline",
    "header_value_out_of_range",
    "invalid_frame_rate",
    "content_before_version",
    "joint_count_mismatch",
    "mesh_count_mismatch",
    "vert_count_mismatch",
    "tri_count_mismatch",
    "weight_count_mismatch",
    "element_index_mismatch",
    "hierarchy_count_mismatch",
    "baseframe_count_mismatch",
    "bounds_count_mismatch",
    "frame_count_mismatch",
    "frame_number_mismatch",
    "frame_component_count_mismatch",
)
