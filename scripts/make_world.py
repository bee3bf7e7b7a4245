#!/usr/bin/env python3
"""Generates the procedurally textured `corridors` world into models/world/corridors/.

Usage: scripts/make_world.py [--seed N] [--out DIR]

Everything is drawn from seeded procedural patterns (ts_drake/world/textures.py);
no image is downloaded. The same seed writes the same files.
"""

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ts_drake.world.build import write_world  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="texture and layout seed")
    parser.add_argument("--out", type=Path, default=ROOT / "models" / "world" / "corridors")
    args = parser.parse_args()
    print(write_world(args.out, args.seed))


if __name__ == "__main__":
    main()
