"""Per-feature weights of the servo law's least squares: depth uncertainty and M-estimators.

`depth` weighting: the desired feature s* is the projection of a pool point
measured by stereo at depth Z, with std sigma_Z = Z^2 sigma_d / (f B). Moving
the point along its pool ray moves s* by ds*/dZ (`desired_depth_sensitivity`),
so s* has a std |ds*/dZ| sigma_Z per coordinate; with the tracked pixel's own
std sigma_px, a row's weight is 1 / sqrt(sigma_px^2 + (ds*/dZ sigma_Z)^2).

`huber` and `tukey`: iteratively reweighted least squares, as ViSP's vpRobust,
on the rows' residuals scaled by their median absolute deviation (MAD). A
feature takes the smaller weight of its two rows: it is an outlier as a whole.
"""

import numpy as np

WEIGHTINGS = ("none", "depth", "huber", "tukey")
HUBER_K = 1.345  # 95 % efficiency at the normal distribution
TUKEY_C = 4.6851  # the same
MAD_TO_SIGMA = 1.4826  # sigma of a normal distribution from its MAD
IRLS_ITERATIONS = 5


def depth_sigma(depth, fx, baseline, disparity_sigma):
    """Stereo depth std sigma_Z = Z^2 sigma_d / (f B) [m]."""
    return np.square(depth) * disparity_sigma / (fx * baseline)


def depth_row_weights(sensitivity, pool_depth, fx, baseline, disparity_sigma, pixel_sigma):
    """Weights (2N,) of the rows (u1, v1, u2, ...), from ds*/dZ (N x 2) and the pool depths (N,)."""
    spread = np.abs(sensitivity) * depth_sigma(pool_depth, fx, baseline, disparity_sigma)[:, None]
    return (1.0 / np.sqrt(pixel_sigma**2 + np.square(spread))).reshape(-1)


def _median(x):
    """np.median of a 1-D array, by one partition (np.median's checks cost more than the work here)."""
    n = len(x)
    k = n // 2
    if n % 2:
        return np.partition(x, k)[k]
    part = np.partition(x, (k - 1, k))
    return 0.5 * (part[k - 1] + part[k])


def robust_scale(residuals, floor):
    """MAD scale of residuals, at least `floor` (a perfect fit must not make every feature an outlier)."""
    mad = _median(np.abs(residuals - _median(residuals)))
    return max(MAD_TO_SIGMA * mad, floor)


def m_estimator_weights(residuals, scale, kind):
    """Huber's or Tukey's biweight weights of residuals at `scale`."""
    r = np.abs(residuals) / scale
    if kind == "huber":
        return np.where(r <= HUBER_K, 1.0, HUBER_K / np.maximum(r, 1e-12))
    if kind == "tukey":
        return np.where(r <= TUKEY_C, np.square(1.0 - np.square(r / TUKEY_C)), 0.0)
    raise ValueError(f"unknown M-estimator {kind!r}")


def per_feature(row_weights):
    """The smaller weight of each feature's two rows, for both rows (2N,)."""
    w = np.asarray(row_weights).reshape(-1, 2).min(axis=1)
    return np.repeat(w, 2)
