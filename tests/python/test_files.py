# SPDX-License-Identifier: MIT
"""One writer and one reader of each file (docs/api.md, Files): sweep(out=...) writes the CLI's
sweep files through the library's store and resumes them; animate.to_json writes a recording
through the library's writer, the very text of `lighthill view --recording`."""
import os
import re

import numpy as np
import pytest

import lighthill as lh
from lighthill import OptionError, animate

GRID = dict(freq=[0.6, 0.8], amp_deg=[30.0], waves=[1.0], turn=[0.0, 0.2], duration=3.0)
CLI_GRID = ("--freq", "0.6,0.8", "--amp", "30", "--waves", "1", "--turn", "0,0.2",
            "--duration", "3", "--quiet")


def _read(p):
    with open(p, "rb") as f:
        return f.read()


def test_sweep_out_is_the_cli_files(model, cli, tmp_path):
    a, c = str(tmp_path / "py.csv"), str(tmp_path / "cli.csv")
    got = lh.sweep(model, out=a, **GRID)
    cli("sweep", *CLI_GRID, "--out", c)
    assert _read(a) == _read(c) and _read(a + ".json") == _read(c + ".json")
    mem = lh.sweep(model, **GRID)  # the values read back from the rows: the same doubles
    assert list(got) == list(mem)
    for k in mem:
        if k == "status":
            assert list(got[k]) == list(mem[k])
        else:
            assert np.array_equal(got[k], mem[k], equal_nan=True), k


def test_sweep_out_resumes(model, cli, tmp_path):
    p = str(tmp_path / "s.csv")
    lh.sweep(model, out=p, **GRID)
    full = _read(p)
    cut = full[:full.index(b"\n", full.index(b"\n") + 1) + 9]  # one row and a partial one
    with open(p, "wb") as f:
        f.write(cut)
    lh.sweep(model, out=p, **GRID)
    assert _read(p) == full
    cli("sweep", *CLI_GRID, "--out", p)  # the CLI resumes the same file: nothing to run
    assert _read(p) == full
    with pytest.raises(OptionError, match=r"s\.csv\.json' does not match this run: "
                                          r"\"duration_s\" is 3 there, 4 for this run"):
        lh.sweep(model, out=p, **dict(GRID, duration=4.0))
    with open(p, "ab") as f:
        f.write(b"0.7,30,1,0,,,,,,,,,,,,,,,,,,diverged\n")
    with pytest.raises(OptionError, match="line 6 is not a row of this sweep"):
        lh.sweep(model, out=p, **GRID)


def test_recording_one_writer(cli, tmp_path, root):
    """to_json of the CLI's recording read back is the CLI's text: the same writer (up to -0,
    which Python's json reads as the integer 0)."""
    rec = tmp_path / "r.json"
    cli("view", "--recording", rec, "--model", os.path.join(root, "models", "eel3d.json"),
        "--duration", 1.5, "--fps", 20, "--quiet")
    text = open(rec, encoding="utf-8").read()
    again = animate.to_json(animate.from_json(text))
    assert again == re.sub(r"(?<=[\[ ])-0(?=[,\]])", "0", text)
    two = animate.to_json([animate.from_json(text), animate.from_json(text)])
    assert two.startswith('{\n  "format": "lighthill recording",\n  "version": 1,\n  "runs": [{')


def test_sweep_out_locked(model, tmp_path):
    """A file another sweep holds (its lock file flock'd) is refused: OSError, nothing written."""
    import fcntl
    p = str(tmp_path / "l.csv")
    with open(p + ".lock", "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        with pytest.raises(OSError, match=r"is locked \(its lock file '.*l\.csv\.lock' is held\)"):
            lh.sweep(model, out=p, **GRID)
    assert not os.path.exists(p) and not os.path.exists(p + ".json")
