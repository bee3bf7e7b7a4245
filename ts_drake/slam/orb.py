"""ORB features spread over the image as ORB-SLAM2's ORBextractor spreads them: OpenCV's ORB supplies the
corners, their Harris responses and orientations, and the descriptors on each level; the distribution
(distribution.py) keeps each level's quota of them.
"""

from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np

from ts_drake.slam.distribution import RESPONSE, keep_on_level, level_quotas


def opencv_level_budgets(n_features, scale_factor, n_levels):
    """OpenCV's split of an ORB budget over the levels (ORB_Impl's float arithmetic, with the scale factor as the
    float ORB::create takes): the corners each level offers to the distribution."""
    f32 = np.float32
    factor = f32(1.0 / float(f32(scale_factor)))
    desired = f32(n_features) * (f32(1) - factor) / (f32(1) - f32(pow(float(factor), float(n_levels))))
    budgets = []
    for _ in range(n_levels - 1):
        budgets.append(int(np.rint(desired)))
        desired = f32(desired * factor)
    return budgets + [max(n_features - sum(budgets), 0)]


def opencv_level_scales(scale_factor, n_levels):
    """Each level's scale, as ORB_Impl computes it (float(pow(double(float(scale_factor)), level)))."""
    return [np.float32(pow(float(np.float32(scale_factor)), level)) for level in range(n_levels)]


class OrbExtractor:
    """ORB on one or two images at once (two threads: OpenCV's calls and the compiled distribution release the
    GIL).

    The pyramid is built once per image as OpenCV's ORB builds it (each level resized from the one before,
    INTER_LINEAR_EXACT), and OpenCV's ORB runs on each level alone: it gives the corners, Harris responses and
    orientations that one ORB call over all levels gives, and, on the distributed corners, the same descriptors
    (tests/test_orb.py checks both against the single call). Between the two the distribution keeps each
    level's quota, finest level first, so a level's corners are tested against the finer levels' kept ones.
    """

    def __init__(self, config):
        self.config = config
        self.quotas = level_quotas(config.n_features, config.scale_factor, config.n_levels)
        # OpenCV splits its own budget over the levels in the same proportions, so each level
        # offers `candidates_per_feature` corners per feature of its quota to the quadtree.
        budgets = opencv_level_budgets(config.candidates_per_feature * config.n_features, config.scale_factor,
                                       config.n_levels)
        self.scales = opencv_level_scales(config.scale_factor, config.n_levels)
        self.radii = [config.duplicate_px * config.scale_factor**level for level in range(config.n_levels)]
        self._orbs = [[cv2.ORB_create(nfeatures=budget, scaleFactor=config.scale_factor, nlevels=1,
                                      fastThreshold=config.fast_threshold) for budget in budgets] for _ in range(2)]
        # The compiled distribution is compiled (or loaded from numba's cache) here, in the calling thread, before
        # the two threads first call it at once.
        keep_on_level(np.zeros((1, 2)), np.zeros(1), np.zeros((1, 2)), 1, 1.0)
        self._pool = ThreadPoolExecutor(2)

    def pyramid(self, gray):
        """The image at each level, as OpenCV's ORB resizes it."""
        height, width = gray.shape
        levels = [gray]
        for scale in self.scales[1:]:
            size = (int(np.rint(np.float32(width) / scale)), int(np.rint(np.float32(height) / scale)))
            levels.append(cv2.resize(levels[-1], size, interpolation=cv2.INTER_LINEAR_EXACT))
        return levels

    def _one(self, orbs, gray):
        kept_uv = np.zeros((0, 2))
        uv, octave, descriptors = [], [], []
        for level, (orb, image) in enumerate(zip(orbs, self.pyramid(gray))):
            if self.quotas[level] == 0:
                continue
            keypoints = orb.detect(image, None)
            if not keypoints:
                continue
            # Level-0 coordinates as ORB's single call gives them: the level's (whole) pixels times its scale.
            level_uv = (cv2.KeyPoint_convert(keypoints) * self.scales[level]).astype(float)
            response = np.fromiter(map(RESPONSE, keypoints), float, len(keypoints))
            keep = keep_on_level(level_uv, response, kept_uv, self.quotas[level], self.radii[level])
            keypoints, level_descriptors = orb.compute(image, [keypoints[i] for i in keep])
            if level_descriptors is None or not keypoints:
                continue
            level_uv = cv2.KeyPoint_convert(keypoints) * self.scales[level]
            uv.append(level_uv)
            octave.append(np.full(len(keypoints), level))
            descriptors.append(level_descriptors)
            kept_uv = np.concatenate([kept_uv, level_uv.astype(float)])
        if not uv:
            return np.zeros((0, 2), np.float32), np.zeros(0, int), np.zeros((0, 32), np.uint8)
        return np.concatenate(uv), np.concatenate(octave), np.concatenate(descriptors)

    def extract(self, *grays):
        """(uv, octave, descriptors) of each image."""
        if len(grays) == 1:
            return [self._one(self._orbs[0], grays[0])]
        futures = [self._pool.submit(self._one, orbs, g) for orbs, g in zip(self._orbs, grays)]
        return [f.result() for f in futures]
