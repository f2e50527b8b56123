"""MD7xx: md5camera header values, cuts and camera frames (docs/engine.md §4)."""

MODULES = (
    "invalid_camera_frame_count",
    "invalid_camera_frame_rate",
    "invalid_camera_cut_count",
    "camera_cut_out_of_range",
    "camera_cuts_not_ascending",
    "camera_frame_count_mismatch",
    "camera_cut_count_mismatch",
    "invalid_camera_fov",
    "invalid_camera_quaternion",
)


def header_int(doc, attr: str):
    """(int value, Scalar) of a camera header value, or (None, Scalar|None) when unreadable."""
    s = getattr(doc, attr, None)
    if s is None:
        return None, None
    return s.int_value, s


def valid_frames(doc) -> int | None:
    """numFrames when the engine accepts it (>= 1), else None."""
    n, _ = header_int(doc, "num_frames")
    return n if n is not None and n >= 1 else None


def valid_cuts(doc) -> int | None:
    """numCuts when the engine accepts it (0..numFrames), else None."""
    n, _ = header_int(doc, "num_cuts")
    f = valid_frames(doc)
    return n if n is not None and f is not None and 0 <= n <= f else None
