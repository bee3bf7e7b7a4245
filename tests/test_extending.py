"""docs/extending.md: every Python example of the guide runs, each in a fresh process, and its checks hold."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

GUIDE = Path(__file__).resolve().parents[1] / "docs" / "extending.md"
EXAMPLES = re.findall(r"^```python\n(.*?)^```", GUIDE.read_text(), flags=re.S | re.M)
TITLES = [re.findall(r"^## (.+)$", GUIDE.read_text()[: GUIDE.read_text().index(code)], flags=re.M)[-1]
          for code in EXAMPLES]


def test_the_guide_has_its_three_examples():
    assert TITLES == ["A method: a new pose source", "A world: your building as an SDF", "A camera rig"]


@pytest.mark.slow
@pytest.mark.parametrize("code", EXAMPLES, ids=TITLES)
def test_example_runs(code, tmp_path):
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.strip(), "an example prints what it measured"
