"""ts_drake: trajectory servoing through unknown environments, as a Drake systems diagram.

    scenario.py    the Scenario dataclass tree that defines a diagram
    methods.py     the tracking methods as data
    diagram.py     builds the closed loop of a scenario
    simulation.py  simulates it (simulate) and runs the main job (run)
    measure.py     metrics.json of a simulated run
    plant/ trajectory/ sensors/ slam/ features/ servo/ control/   the blocks of the diagram
    report/        what a run writes; bench/: the paper's protocol and the performance benchmark
"""

from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parent
ROOT_DIR = PACKAGE_ROOT.parent  # the checkout (the package is installed editable)
MODELS_DIR = ROOT_DIR / "models"
DIAGRAMS_DIR = ROOT_DIR / "diagrams"
