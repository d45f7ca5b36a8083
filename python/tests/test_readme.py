"""The README's Python snippets run as written, from the repository's root, after the install
line the README gives (`pip install "./python[gym]"`: numpy and gymnasium). The second snippet
trains with sb3-contrib, which that line does not install: it runs where sb3-contrib is
installed, and is skipped otherwise (CI installs gymnasium, not torch)."""

from __future__ import annotations

import importlib.util
import os
import re

import pytest

from conftest import REPO


def snippets() -> list[str]:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_the_readme_has_its_two_snippets():
    found = snippets()
    assert len(found) == 2
    assert "DebrisTourEnv" in found[0] and "MaskablePPO" in found[1]


def test_the_first_snippet_runs_with_the_gym_extra(monkeypatch, capsys):
    monkeypatch.chdir(REPO)
    namespace: dict = {}
    exec(compile(snippets()[0], "README.md (first Python snippet)", "exec"), namespace)
    printed = capsys.readouterr().out
    assert "days" in printed
    plan, env = namespace["plan"], namespace["env"]
    assert len(set(plan.sequence)) == 10
    assert env.action_masks().dtype == bool
    assert namespace["reward"] <= 0.0


@pytest.mark.skipif(
    importlib.util.find_spec("sb3_contrib") is None or not os.environ.get("KESSLER_README_SB3"),
    reason="the second snippet needs sb3-contrib (pip install './python[sb3]') and "
    "KESSLER_README_SB3=1: it trains for 50,000 steps",
)
def test_the_second_snippet_runs_with_the_sb3_extra(monkeypatch):
    monkeypatch.chdir(REPO)
    namespace: dict = {}
    exec(compile(snippets()[0] + snippets()[1], "README.md (Python snippets)", "exec"), namespace)
    assert namespace["model"].num_timesteps >= 50_000
