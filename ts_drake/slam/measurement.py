"""The stereo measurement model: how a keypoint observes a map point, and how far off an observation is.

A stereo observation is (uL, v, uR). uR comes from refining the match of the left patch, so its error is uL's
plus a much smaller disparity error: the residuals (uL, v, uR - uL) are independent, with standard deviations
(sigma, sigma, sigma_disparity), each scaled by the keypoint's pyramid scale. An observation without stereo
has (uL, v) only. Tracking (motion-only bundle adjustment and its outlier test) and the back end (the factors'
noise and their outlier test) both use this model, with one Huber threshold and one chi-square bound.
"""

from dataclasses import dataclass

import numpy as np

from ts_drake.slam.camera_model import StereoRig

CHI2_STEREO_95 = 7.815  # the 95 % chi-square bound, 3 degrees of freedom


@dataclass(frozen=True)
class StereoMeasurementModel:
    rig: StereoRig
    pixel_sigma: float  # std of a level-0 keypoint's uL and v [px]
    disparity_sigma: float  # std of a level-0 stereo disparity [px]
    scale_factor: float  # the pyramid's scale between levels
    huber_k: float  # Huber threshold on the whitened error

    @staticmethod
    def of(rig, backend_config, scale_factor):
        """The model of a rig with the back end's noise figures (BackEndConfig) and the front end's pyramid."""
        return StereoMeasurementModel(rig, backend_config.pixel_sigma, backend_config.disparity_sigma, scale_factor,
                                      backend_config.huber_k)

    def sigmas(self, octave):
        """(sigma of uL and v, sigma of the disparity) [px] of keypoints on pyramid levels `octave`."""
        scale = self.scale_factor ** octave
        return self.pixel_sigma * scale, self.disparity_sigma * scale

    def covariance(self, octave):
        """The covariance of one observation (uL, uR, v) of a keypoint on level `octave`, as GTSAM's stereo factor
        takes it: uL and uR share the keypoint's error."""
        scale = self.scale_factor ** octave
        s2, d2 = (self.pixel_sigma * scale) ** 2, (self.disparity_sigma * scale) ** 2
        return np.array([[s2, s2, 0.0], [s2, s2 + d2, 0.0], [0.0, 0.0, s2]])

    def whitened(self, p_C, uv, u_right, sigma, sigma_disparity):
        """Whitened residuals (uL, v, disparity) of observations (uv N x 2, u_right NaN without stereo) of points p_C
        (N x 3, in the observing camera), N x 3; the disparity residual is 0 without stereo."""
        rig = self.rig
        stereo = np.isfinite(u_right)
        z = np.maximum(p_C[:, 2], 1e-6)
        ru = (rig.fx * p_C[:, 0] / z + rig.cx - uv[:, 0]) / sigma
        rv = (rig.fy * p_C[:, 1] / z + rig.cy - uv[:, 1]) / sigma
        measured = np.where(stereo, u_right - uv[:, 0], 0.0)
        rd = np.where(stereo, (-rig.fx_baseline / z - measured) / sigma_disparity, 0.0)
        return np.stack([ru, rv, rd], 1)

    def outliers(self, p_C, uv, u_right, octave):
        """Mask of observations beyond the 95 % chi-square bound, or of points behind the camera."""
        sigma, sigma_disparity = self.sigmas(octave)
        chi2 = np.sum(self.whitened(p_C, uv, u_right, sigma, sigma_disparity) ** 2, axis=1)
        return (chi2 > CHI2_STEREO_95) | (p_C[:, 2] <= 0)
