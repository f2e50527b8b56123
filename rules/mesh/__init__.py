"""MD4xx: md5mesh verts, triangles and weights."""

MODULES = (
    "vertex_without_weights",
    "weight_range_out_of_bounds",
    "weight_joint_out_of_range",
    "weight_bias_out_of_range",
    "weight_sum_not_one",
    "tri_index_out_of_range",
    "degenerate_triangle",
    "empty_mesh",
    "too_many_weights",
    "empty_shader",
    "unused_weight",
    "unused_vertex",
)
