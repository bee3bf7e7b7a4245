"""Textures as the rasteriser samples them: every material's mip pyramid packed into one texel array.

Each level halves the one before (sizes rounded down, at least 1) by the rounded mean of 2 x 2 texels, in
integers, so the pyramid is the same on every processor. A material without a texture gets a 1 x 1 white
one, so that every face samples the same way and its diffuse colour alone sets its colour.
"""

from dataclasses import dataclass

import numpy as np


@dataclass
class TextureAtlas:
    texels: np.ndarray  # N uint32 (r | g << 8 | b << 16): every level of every texture, rows from the top, in turn
    offsets: np.ndarray  # materials x levels int64: where a level starts in `texels`
    widths: np.ndarray  # materials x levels int64
    heights: np.ndarray  # materials x levels int64
    levels: np.ndarray  # materials int64: how many levels each has
    diffuse: np.ndarray  # materials x 4 float64: the colour that multiplies the texture (and its alpha)


def half(image):
    """The next mip level: the rounded mean of each 2 x 2 block (an odd last row or column is dropped)."""
    h, w = max(image.shape[0] // 2, 1), max(image.shape[1] // 2, 1)
    rows = image[: 2 * h] if image.shape[0] > 1 else np.concatenate([image, image])
    block = rows[: 2 * h].reshape(h, 2, -1, 3)
    if image.shape[1] > 1:
        block = block[:, :, : 2 * w].reshape(h, 2, w, 2, 3).astype(np.uint16)
    else:
        block = np.repeat(block, 2, axis=2).reshape(h, 2, w, 2, 3).astype(np.uint16)
    return ((block.sum(axis=(1, 3)) + 2) // 4).astype(np.uint8)


def pyramid(image):
    levels = [np.ascontiguousarray(image, np.uint8)]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        levels.append(half(levels[-1]))
    return levels


def packed(rgb):
    """N x 3 uint8 texels as N uint32, r | g << 8 | b << 16 (one load a texel)."""
    rgb = rgb.astype(np.uint32)
    return np.ascontiguousarray(rgb[:, 0] | (rgb[:, 1] << 8) | (rgb[:, 2] << 16))


def texture_atlas(materials):
    """The atlas of `materials` (ts_drake.render.mesh.Material list)."""
    white = np.full((1, 1, 3), 255, np.uint8)
    pyramids = [pyramid(white if m.texture is None else m.texture) for m in materials]
    depth = max(len(p) for p in pyramids)
    offsets = np.zeros((len(materials), depth), np.int64)
    widths = np.ones((len(materials), depth), np.int64)
    heights = np.ones((len(materials), depth), np.int64)
    chunks, start = [], 0
    for m, levels in enumerate(pyramids):
        for level, image in enumerate(levels):
            offsets[m, level], heights[m, level], widths[m, level] = start, image.shape[0], image.shape[1]
            chunks.append(image.reshape(-1, 3))
            start += image.shape[0] * image.shape[1]
    return TextureAtlas(packed(np.concatenate(chunks)), offsets, widths, heights,
                        np.array([len(p) for p in pyramids], np.int64),
                        np.array([m.diffuse for m in materials], float).reshape(-1, 4))
