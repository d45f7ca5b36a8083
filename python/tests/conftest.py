"""Shared fixtures: the repository's test data and the `kessler` binary to compare with."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import kessler_adr as k

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "testdata" / "data"
REFERENCE = REPO / "testdata" / "reference"
IRIDIUM_2021 = DATA / "iridium-33-debris-2021-10-02.tle"


def kessler_binary() -> Path | None:
    """`KESSLER_BIN`, else a built `kessler` in the workspace's target folder. `.ci/run` sets
    KESSLER_BIN, so there a missing binary fails instead of skipping."""
    given = os.environ.get("KESSLER_BIN")
    if given:
        path = Path(given)
        if not path.is_file():
            pytest.fail(f"KESSLER_BIN={given} is not a file")
        return path
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("debug", "release"):
        candidate = target / profile / "kessler"
        if candidate.is_file():
            return candidate
    found = shutil.which("kessler")
    return Path(found) if found else None


@pytest.fixture(scope="session")
def cli():
    """Runs the `kessler` CLI and returns its parsed JSON stdout."""
    binary = kessler_binary()
    if binary is None:
        pytest.skip("no kessler binary (build it with cargo, or set KESSLER_BIN)")

    def run(*args: str, json_out: bool = True):
        done = subprocess.run([str(binary), *args], capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise AssertionError(f"kessler {' '.join(args)} failed: {done.stderr}")
        return json.loads(done.stdout) if json_out else done.stdout

    return run


@pytest.fixture(scope="session")
def iridium() -> k.Catalog:
    return k.Catalog.load(IRIDIUM_2021)


@pytest.fixture(scope="session")
def builtin() -> k.Catalog:
    return k.Catalog.builtin()


@pytest.fixture(scope="session")
def scenarios(iridium: k.Catalog) -> list[k.Scenario]:
    """Three evaluation scenarios of 8 objects of the 2021-10-02 Iridium 33 file."""
    return k.Scenario.sample(iridium, split="eval", count=3, objects=8, seed=1)
