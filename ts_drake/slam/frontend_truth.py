"""The front end's output against the rendered truth: distinct keypoints and stereo disparity errors."""

import numpy as np
from scipy.spatial import cKDTree

DUPLICATE_PX = 1.5  # the measure's definition: keypoints closer than this are one location
OFF_PX = 1.0  # a disparity error beyond this is a bad match


def distinct_count(uv, radius=DUPLICATE_PX):
    """Keypoints with no other keypoint within `radius` px."""
    if len(uv) < 2:
        return len(uv)
    neighbours = cKDTree(uv).query_ball_point(uv, radius, return_length=True)
    return int(np.sum(neighbours == 1))


def disparity_errors(features, depth, fx_baseline, config):
    """Per stereo match of `features` (from a front end with FrontEndConfig `config`) against the
    rendered left depth image: (|error| [px] around the keypoint, |error| at its own pixel, whether
    it is near a depth edge); NaN errors where the truth is unknown (depth beyond the far clip).

    The true disparity is fx B / Z. "Around" is the smallest error within the keypoint's precision,
    scale^octave px (at least 1) of its pixel: a keypoint on an occluding contour is right when it
    matches either surface. Near an edge: a disparity step of more than OFF_PX inside the stereo
    refinement's window around the keypoint.
    """
    matched = np.flatnonzero(np.isfinite(features.u_right))
    height, width = depth.shape
    known = np.isfinite(depth) & (depth > 0)
    true_disparity = np.where(known, fx_baseline / np.where(known, depth, 1.0), 0.0)
    errors, centre_errors, near_edge = np.zeros(len(matched)), np.zeros(len(matched)), np.zeros(len(matched), bool)
    w = config.refine_half_window
    for k, i in enumerate(matched):
        u, v = np.rint(features.uv[i]).astype(int)
        u, v = min(max(u, 0), width - 1), min(max(v, 0), height - 1)
        r = max(1, int(np.ceil(config.scale_factor ** features.octave[i])))
        around = np.s_[max(v - r, 0):v + r + 1, max(u - r, 0):u + r + 1]
        measured = features.uv[i, 0] - features.u_right[i]
        window = np.s_[max(v - w, 0):v + w + 1, max(u - w, 0):u + w + 1]
        if not known[around].all():
            errors[k] = centre_errors[k] = np.nan
            continue
        errors[k] = np.min(np.abs(measured - true_disparity[around]))
        centre_errors[k] = abs(measured - true_disparity[v, u])
        step = np.max(np.abs(true_disparity[window] - true_disparity[v, u]))
        near_edge[k] = (not known[window].all()) or step > OFF_PX
    return errors, centre_errors, near_edge
