#!/usr/bin/env python3
"""Writes the Foxglove layout for run.mcap (ts_drake/report/foxglove_layout.py).

Usage: scripts/foxglove_layout.py [--out docs/foxglove_layout.json]

Open it in Foxglove with Layouts > Import from file, then open a run's run.mcap (docs/logging.md).
"""

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ts_drake.report.foxglove_layout import layout_json  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "foxglove_layout.json"), help="the layout file")
    args = parser.parse_args()
    Path(args.out).write_text(layout_json())
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
