# SPDX-License-Identifier: MIT
"""Shared fixtures of the Python tests: the model, the CLI to compare with."""
import json
import os
import subprocess

import pytest

import lighthill as lh

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def _cli_path():
    p = os.environ.get("LIGHTHILL_CLI") or os.path.join(ROOT, "build", "lighthill")
    return p if os.path.isfile(p) and os.access(p, os.X_OK) else None


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """Run the lighthill CLI: cli(args..., input=None) -> stdout (str); fails the test on a
    non-zero exit."""
    path = _cli_path()
    if path is None:
        pytest.skip("the lighthill CLI is not built (set LIGHTHILL_CLI)")

    def run(*args, input=None):
        p = subprocess.run([path] + [str(a) for a in args], input=input, capture_output=True,
                           text=True, timeout=120)
        assert p.returncode == 0, "lighthill %s: %s" % (" ".join(map(str, args)), p.stderr)
        return p.stdout

    return run


@pytest.fixture(scope="session")
def model():
    return lh.Model.amphibot3()


@pytest.fixture(scope="session")
def stiff_fluid_model(model):
    """AmphiBot III in a fluid with C_d = 100: diverges at dt = 5e-3."""
    j = json.loads(model.to_json())
    j["fluid"]["cd"] = 100
    return lh.Model.from_json(json.dumps(j))
