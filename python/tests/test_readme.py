"""The README's Python blocks run as written, with the repository's files at hand, as a new
user would paste them (the Ray block joins the local Ray the tests start instead of a cluster)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_a_readme_block_runs(index, tmp_path):
    code = BLOCKS[index]
    # No cluster here: the block's `ray.init(address="auto")` becomes a local Ray.
    code = code.replace('ray.init(address="auto")', "ray.init(num_cpus=2, include_dashboard=False)")
    # The repository's files as the blocks name them; what they write stays in tmp_path.
    for name in ("experiments", "examples"):
        (tmp_path / name).symlink_to(ROOT / name)
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=600,
        env={**__import__("os").environ, "MPLBACKEND": "Agg"},
    )
    assert out.returncode == 0, f"block {index}:\n{code}\n{out.stderr[-3000:]}"
