"""Procedural textures for the world's walls, floor and ceiling.

Every texture is a pure function of an integer seed, so `ts-drake make-world`
regenerates the same world byte for byte. The patterns are chosen for visual
SLAM: corners at several scales (text, polygons, bricks), no long periodic
structure that would make feature matching ambiguous, and moderate contrast so
that the lit images are neither black nor saturated.
"""

import cv2
import numpy as np

from ts_drake import noise

_FONTS = (
    cv2.FONT_HERSHEY_SIMPLEX,
    cv2.FONT_HERSHEY_DUPLEX,
    cv2.FONT_HERSHEY_COMPLEX,
    cv2.FONT_HERSHEY_TRIPLEX,
    cv2.FONT_HERSHEY_PLAIN,
)
_GLYPHS = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789#%&@+=?"


def value_noise(rng, size, octaves=5, base_cells=4):
    """Multi-octave value noise in [0, 1], shape (size, size)."""
    out = np.zeros((size, size), np.float32)
    amplitude, total = 1.0, 0.0
    for octave in range(octaves):
        cells = base_cells * 2**octave
        grid = rng.random((cells + 1, cells + 1)).astype(np.float32)
        out += amplitude * cv2.resize(grid, (size, size), interpolation=cv2.INTER_CUBIC)
        total += amplitude
        amplitude *= 0.55
    out /= total
    return np.clip((out - out.min()) / max(float(np.ptp(out)), 1e-6), 0.0, 1.0)


def _random_colour(rng, low=40, high=230):
    return tuple(int(c) for c in rng.integers(low, high, 3))


def _tinted_noise(rng, size):
    """A colour wash: two random colours blended by value noise."""
    a = np.array(_random_colour(rng), np.float32)
    b = np.array(_random_colour(rng), np.float32)
    t = value_noise(rng, size)[..., None]
    return (a * (1 - t) + b * t).astype(np.uint8)


def _draw_text(rng, img, count):
    size = img.shape[0]
    for _ in range(count):
        text = "".join(rng.choice(list(_GLYPHS), rng.integers(2, 8)))
        scale = float(rng.uniform(0.6, 3.0))
        thickness = int(rng.integers(1, 5))
        org = (int(rng.integers(-20, size - 20)), int(rng.integers(20, size + 10)))
        cv2.putText(img, text, org, rng.choice(_FONTS), scale, _random_colour(rng, 0, 255),
                    thickness, cv2.LINE_AA)


def _draw_shapes(rng, img, count):
    size = img.shape[0]
    for _ in range(count):
        colour = _random_colour(rng, 0, 255)
        kind = rng.integers(0, 4)
        centre = (int(rng.integers(0, size)), int(rng.integers(0, size)))
        r = int(rng.integers(6, size // 6))
        if kind == 0:
            cv2.circle(img, centre, r, colour, -1 if rng.random() < 0.6 else 3, cv2.LINE_AA)
        elif kind == 1:
            p2 = (centre[0] + int(rng.integers(-2 * r, 2 * r)), centre[1] + int(rng.integers(-2 * r, 2 * r)))
            cv2.rectangle(img, centre, p2, colour, -1 if rng.random() < 0.6 else 3)
        elif kind == 2:
            pts = np.array(centre) + rng.integers(-r, r, (int(rng.integers(3, 7)), 2))
            cv2.fillPoly(img, [pts.astype(np.int32)], colour, cv2.LINE_AA)
        else:
            pts = np.array(centre) + rng.integers(-2 * r, 2 * r, (int(rng.integers(3, 8)), 2))
            cv2.polylines(img, [pts.astype(np.int32)], False, colour, int(rng.integers(2, 6)), cv2.LINE_AA)


def poster_wall(rng, size):
    """Painted wall with posters: text, shapes and framed pictures."""
    img = _tinted_noise(rng, size)
    for _ in range(int(rng.integers(2, 5))):
        x0, y0 = (int(v) for v in rng.integers(0, size * 3 // 4, 2))
        w, h = (int(v) for v in rng.integers(size // 6, size // 2, 2))
        poster = _tinted_noise(rng, max(w, h))[:h, :w].copy()
        _draw_shapes(rng, poster, 6)
        _draw_text(rng, poster, 4)
        x1, y1 = min(x0 + w, size), min(y0 + h, size)
        img[y0:y1, x0:x1] = poster[: y1 - y0, : x1 - x0]
        cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), _random_colour(rng, 0, 80), 4)
    _draw_text(rng, img, 6)
    return img


def brick_wall(rng, size):
    """Bricks with per-brick colour, jittered courses and stains."""
    img = np.empty((size, size, 3), np.uint8)
    img[:] = _random_colour(rng, 150, 210)
    brick_h = int(rng.integers(size // 20, size // 10))
    base = np.array(_random_colour(rng, 70, 200), np.int32)
    y, row = 0, 0
    while y < size:
        brick_w = int(rng.integers(2 * brick_h, 4 * brick_h))
        x = -int(rng.integers(0, brick_w))
        while x < size:
            w = brick_w + int(rng.integers(-brick_h // 2, brick_h // 2 + 1))
            colour = np.clip(base + rng.integers(-50, 50, 3), 0, 255)
            cv2.rectangle(img, (x + 2, y + 2), (x + w - 2, y + brick_h - 2), tuple(int(c) for c in colour), -1)
            x += w
        y += brick_h
        row += 1
    stain = value_noise(rng, size)[..., None]
    img = (img * (0.6 + 0.5 * stain)).clip(0, 255).astype(np.uint8)
    _draw_text(rng, img, 3)
    return img


def mosaic_wall(rng, size):
    """Voronoi mosaic of random colours with dark grout."""
    seeds = rng.random((int(rng.integers(60, 160)), 2)) * size
    colours = rng.integers(30, 240, (len(seeds), 3))
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    d = (xx[..., None] - seeds[:, 0]) ** 2 + (yy[..., None] - seeds[:, 1]) ** 2
    order = np.argsort(d, axis=2)
    nearest = order[..., 0]
    img = colours[nearest].astype(np.uint8)
    d_sorted = np.take_along_axis(d, order[..., :2], axis=2)
    grout = (np.sqrt(d_sorted[..., 1]) - np.sqrt(d_sorted[..., 0])) < 2.5
    img[grout] = (25, 25, 25)
    return img


def graffiti_wall(rng, size):
    """Noise wash with thick random strokes and tags."""
    img = _tinted_noise(rng, size)
    for _ in range(int(rng.integers(8, 16))):
        pts = np.cumsum(rng.normal(0, size / 10, (int(rng.integers(4, 9)), 2)), axis=0)
        pts += rng.integers(0, size, 2)
        cv2.polylines(img, [pts.astype(np.int32)], False, _random_colour(rng, 0, 255),
                      int(rng.integers(3, 14)), cv2.LINE_AA)
    _draw_shapes(rng, img, 10)
    _draw_text(rng, img, 8)
    return img


def floor_tiles(rng, size):
    """Speckled floor tiles (terrazzo-like) with faint grout lines."""
    base = np.array(_random_colour(rng, 90, 170), np.float32)
    speckle = rng.random((size, size)).astype(np.float32)
    img = np.empty((size, size, 3), np.float32)
    img[:] = base
    img *= (0.75 + 0.5 * value_noise(rng, size, octaves=4))[..., None]
    chips = speckle > 0.93
    img[chips] = rng.integers(20, 250, (int(chips.sum()), 3))
    img = cv2.GaussianBlur(img, (3, 3), 0)
    tiles = int(rng.integers(2, 5))
    step = size // tiles
    for i in range(tiles + 1):
        cv2.line(img, (0, i * step), (size, i * step), (40, 40, 40), 3)
        cv2.line(img, (i * step, 0), (i * step, size), (40, 40, 40), 3)
    _draw_shapes(rng, img, 4)
    return img.clip(0, 255).astype(np.uint8)


def ceiling_tiles(rng, size):
    """Acoustic ceiling tiles: light, with holes and a grid."""
    img = np.empty((size, size, 3), np.uint8)
    img[:] = _random_colour(rng, 180, 220)
    holes = rng.integers(0, size, (int(size * 3), 2))
    for x, y in holes:
        cv2.circle(img, (int(x), int(y)), int(rng.integers(1, 4)), (90, 90, 90), -1)
    step = size // 2
    for i in range(3):
        cv2.line(img, (0, i * step), (size, i * step), (60, 60, 60), 6)
        cv2.line(img, (i * step, 0), (i * step, size), (60, 60, 60), 6)
    return img


WALL_PATTERNS = (poster_wall, brick_wall, mosaic_wall, graffiti_wall)


def wall_texture(seed, size=512):
    """The seed-th wall texture (RGB, uint8)."""
    rng = noise.generator(noise.WALL_TEXTURE, seed)
    return WALL_PATTERNS[seed % len(WALL_PATTERNS)](rng, size)


def floor_texture(seed, size=512):
    return floor_tiles(noise.generator(noise.FLOOR_TEXTURE, seed), size)


def ceiling_texture(seed, size=512):
    return ceiling_tiles(noise.generator(noise.CEILING_TEXTURE, seed), size)
