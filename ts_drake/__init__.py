"""ts_drake: trajectory servoing through unknown environments, as a Drake systems diagram."""

from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parent
MODELS_DIR = PACKAGE_ROOT.parent / "models"
DIAGRAMS_DIR = PACKAGE_ROOT.parent / "diagrams"
