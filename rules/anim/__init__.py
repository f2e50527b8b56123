"""MD5xx: md5anim hierarchy flags, component spans, bounds and baseframe."""

MODULES = (
    "invalid_anim_flags",
    "component_span_out_of_range",
    "animated_components_mismatch",
    "component_span_overlap",
    "inverted_bounds",
    "baseframe_not_frame_zero",
    "no_animated_components",
)
