"""The README's code stays true: its metric example is the shipped methods/curvedness.py."""

import re

from conftest import REPO


def test_readme_example_is_the_shipped_method():
    readme = (REPO / "README.md").read_text()
    section = readme[readme.index("## Adding a metric"):]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert block == (REPO / "methods" / "curvedness.py").read_text()


def test_readme_starts_with_the_two_commands_ci_runs():
    lines = (REPO / "README.md").read_text().splitlines()
    fence = lines.index("```bash")
    demo, tests = lines[fence + 1], lines[fence + 2]
    assert "config/demo.yaml" in demo and demo.startswith("python3.11 -m venv .venv")
    assert tests.endswith(".venv/bin/pytest")
    assert tests in (REPO / ".ci" / "run").read_text()
