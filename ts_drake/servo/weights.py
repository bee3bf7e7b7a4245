"""Per-feature weights of the servo law's least squares: depth uncertainty and M-estimators.

`depth` weighting: the desired feature s* is the projection of a pool point
measured by stereo at depth Z, with std sigma_Z = Z^2 sigma_d / (f B). Moving
the point along its pool ray moves s* by ds*/dZ (`desired_depth_sensitivity`),
so s* has a std |ds*/dZ| sigma_Z per coordinate; with the tracked pixel's own
std sigma_px, a row's error has the variance sigma_px^2 + (ds*/dZ sigma_Z)^2. Its weight in the
normal equations is the inverse of that variance: the row is whitened by its std.

`huber` and `tukey`: iteratively reweighted least squares, as ViSP's vpRobust,
on the rows' residuals scaled by their median absolute deviation (MAD). A
feature takes the smaller weight of its two rows: it is an outlier as a whole.
Unlike vpRobust, a residual is weighed by its distance from the fit (|r|), not
from the residuals' median: a bias common to every feature is an error the law
must correct, not a shift of the inliers.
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


def depth_row_variances(sensitivity, pool_depth, fx, baseline, disparity_sigma, pixel_sigma):
    """Variances (2N,) [px^2] of the rows' image errors (u1, v1, u2, ...), from ds*/dZ (N x 2) and the
    pool depths (N,)."""
    spread = np.abs(sensitivity) * depth_sigma(pool_depth, fx, baseline, disparity_sigma)[:, None]
    return (pixel_sigma**2 + np.square(spread)).reshape(-1)


def depth_row_weights(sensitivity, pool_depth, fx, baseline, disparity_sigma, pixel_sigma):
    """Normal-equation weights (2N,) of the rows (u1, v1, u2, ...): their inverse variances [1/px^2]."""
    return 1.0 / depth_row_variances(sensitivity, pool_depth, fx, baseline, disparity_sigma, pixel_sigma)


def _median(x):
    """np.median of a 1-D array, by one in-place partition of a copy (np.median's and np.partition's
    checks cost more than the work at a few hundred values)."""
    n, a = len(x), np.array(x, float)
    k = n // 2
    if n % 2:
        a.partition(k)
        return a[k]
    a.partition((k - 1, k))
    return 0.5 * (a[k - 1] + a[k])


def robust_scale(residuals, floor):
    """MAD scale of residuals, at least `floor` (a perfect fit must not make every feature an outlier)."""
    deviation = np.abs(residuals - _median(residuals))
    return max(MAD_TO_SIGMA * _median(deviation), floor)


def m_estimator_weights(residuals, scale, kind):
    """Huber's or Tukey's biweight weights of residuals at `scale`."""
    r = np.abs(residuals) / scale
    if kind == "huber":  # 1 up to k, k / r beyond
        return np.minimum(1.0, HUBER_K / np.maximum(r, 1e-12))
    if kind == "tukey":  # (1 - (r / c)^2)^2 up to c, 0 beyond
        return np.square(1.0 - np.square(np.minimum(r / TUKEY_C, 1.0)))
    raise ValueError(f"unknown M-estimator {kind!r}")


def feature_weights(row_residuals, scale, kind):
    """Per-feature weights (N,) from the residuals of its rows (u1, v1, u2, ...): the smaller weight of
    the two rows, which (both weight functions fall with |r|) is the weight of the larger |r|."""
    r = np.abs(row_residuals)
    return m_estimator_weights(np.maximum(r[0::2], r[1::2]), scale, kind)
