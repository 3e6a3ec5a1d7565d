# SPDX-License-Identifier: MIT
"""Each example of examples/python runs with --quick and exits 0."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.normpath(os.path.join(HERE, "..", "..", "examples", "python"))


def run(name, *args):
    p = subprocess.run([sys.executable, os.path.join(EXAMPLES, name), "--quick"] + list(args),
                       capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def test_speed_map(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "map.png"
    out = run("speed_map.py", str(png))
    assert png.exists() and png.stat().st_size > 1000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "fastest" in out


def test_steer():
    out = run("steer.py")
    last = out.strip().splitlines()[-1]
    assert last.startswith("final distance")
    assert float(last.split(":")[-1].split()[0]) < 0.2  # reached the goal


def test_gait_search():
    pytest.importorskip("scipy")
    out = run("gait_search.py")
    assert "best within the servo limit" in out


def test_steer_path(tmp_path):
    """The path-following example on lighthill.envs finishes its path and writes a PNG."""
    pytest.importorskip("matplotlib")
    png = tmp_path / "path.png"
    out = run("steer_path.py", str(png))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 1000
    first = out.strip().splitlines()[0]
    assert first.startswith("finished after"), out
    assert float(first.split("max ")[1].split()[0]) < 0.5  # never far from the path


def test_learn_goto(tmp_path):
    """The evolution strategy on the vector environment improves theta's return on its fixed
    targets over the first generation, and writes the learning curve and the animation."""
    pytest.importorskip("matplotlib")
    Image = pytest.importorskip("PIL.Image")
    png, gif = tmp_path / "curve.png", tmp_path / "goto.gif"
    out = run("learn_goto.py", str(png), str(gif))
    line = [s for s in out.splitlines() if s.startswith("first generation")][0]
    first = float(line.split("return ")[1].split(";")[0])
    last = float(line.split(": ")[-1].split()[0])
    assert last > first + 1.0, out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 1000
    im = Image.open(gif)
    assert im.format == "GIF" and im.n_frames > 10


def test_cpg_dive():
    out = run("cpg_dive.py")
    assert "after the command" in out  # the example itself exits 1 unless the eel dives


def test_go_ashore(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "ashore.png"
    out = run("go_ashore.py", "--png", str(png))  # exits 1 unless the body gets out of the water
    assert "gait switch" in out and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
