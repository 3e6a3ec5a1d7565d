# SPDX-License-Identifier: MIT
"""Recordings as files: lighthill.record's result saves (RecordingResult.save) to the recording
JSON of `lighthill view --recording` and `lighthill animate`, and lighthill.load_recording reads
it back into the same structure; files the CLI writes load; bad files are refused naming the
file and what is wrong."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import lighthill as lh


def same(a, b):
    """a and b hold the same keys and values, arrays and NaN included, of the same types."""
    assert type(a) is type(b) and sorted(a) == sorted(b)
    for k in a:
        x, y = a[k], b[k]
        if isinstance(x, np.ndarray):
            assert isinstance(y, np.ndarray) and x.shape == y.shape and x.dtype == y.dtype, k
            assert np.array_equal(x, y, equal_nan=True), k
        elif isinstance(x, float):
            assert isinstance(y, float) and (x == y or (x != x and y != y)), k
        elif k == "periods":
            assert len(x) == len(y), k
            for p, q in zip(x, y):
                assert sorted(p) == sorted(q)
                for j in p:
                    assert type(p[j]) is type(q[j]) and (p[j] == q[j] or p[j] != p[j]), (k, j)
        elif isinstance(x, dict):
            same(x, y)
        else:
            assert type(x) is type(y) and x == y, k
    return True


@pytest.mark.parametrize("duration", [2.0, 0.5])  # 0.5 s: no full period, speed NaN (null)
def test_save_load_round_trip(model, tmp_path, duration):
    r = lh.record(model, lh.Gait(freq=1.2, amp_deg=30, turn=0.1), duration=duration, fps=10)
    assert isinstance(r, lh.RecordingResult)
    p = tmp_path / "r.json"
    assert r.save(p) == p
    b = lh.load_recording(p)
    assert isinstance(b, lh.RecordingResult)
    same(r, b)
    assert (duration < 1) == (b.speed != b.speed)
    # saved again: the same bytes; the class method reads too
    b.save(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_bytes() == p.read_bytes()
    same(lh.RecordingResult.load(str(p)), r)


def test_round_trip_3d(root, tmp_path):
    m = lh.Model.load(os.path.join(root, "models", "eel3d.json"))
    r = lh.record(m, duration=1, fps=10)
    assert "z" in r
    r.save(tmp_path / "e.json")
    same(r, lh.load_recording(tmp_path / "e.json"))


def test_python_file_is_rendered_by_animate(model, tmp_path):
    """What Python saved is what `lighthill animate` renders: its renderer reads the file."""
    pytest.importorskip("matplotlib")
    pytest.importorskip("PIL")
    r = lh.record(model, duration=1, fps=8)
    p = tmp_path / "r.json"
    r.save(p)
    gif = tmp_path / "r.gif"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.dirname(os.path.dirname(lh.__file__)), os.environ.get("PYTHONPATH", "")]))
    q = subprocess.run([sys.executable, "-m", "lighthill.animate", str(p), "--out", str(gif),
                        "--size", "64x48"], capture_output=True, text=True, timeout=120, env=env)
    assert q.returncode == 0, q.stderr
    assert gif.read_bytes()[:6] == b"GIF89a"


def test_cli_file_loads(model, cli, tmp_path):
    """`lighthill view --recording` writes a file that loads into record()'s structure, the
    same run to the CLI's digits (%.6g, thrust %.5g); saved again it is the CLI's text."""
    p = tmp_path / "cli.json"
    cli("view", "--recording", p, "--duration", 2, "--fps", 10, "--freq", 1.2, "--amp", 30,
        "--quiet")
    b = lh.load_recording(p)
    r = lh.record(model, lh.Gait(freq=1.2, amp_deg=30), duration=2, fps=10)
    assert isinstance(b, lh.RecordingResult) and sorted(b) == sorted(r)
    for k in r:
        if isinstance(r[k], np.ndarray):
            assert b[k].shape == r[k].shape, k
            np.testing.assert_allclose(b[k], r[k], rtol=1e-4, atol=1e-9, err_msg=k)
        elif not isinstance(r[k], (float, dict, list)):
            assert b[k] == r[k], k
    assert [p_["k"] for p_ in b.periods] == [p_["k"] for p_ in r.periods]
    b.save(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_text() == p.read_text()
    # the several-gait form: run picks one
    two = tmp_path / "two.json"
    cli("view", "--recording", two, "--duration", 1, "--fps", 10, "--also", "freq=1.5",
        "--quiet")
    a0, a1 = lh.load_recording(two), lh.load_recording(two, run=1)
    assert a0.gait["freq_hz"] == 1.0 and a1.gait["freq_hz"] == 1.5
    with pytest.raises(ValueError, match=r"two.json: run 2: the file holds 2 recordings"):
        lh.load_recording(two, run=2)


def _good(model):
    return json.loads(lh.animate.to_json(lh.record(model, duration=1, fps=5)))


@pytest.mark.parametrize("edit, msg", [
    (lambda d: b"\xff\xfe", "not UTF-8 text"),
    (lambda d: b'{"format": "lighthill recording",', r"not JSON \(line 1, column 34"),
    (lambda d: [1, 2], "a JSON list, not an object"),
    (lambda d: dict(d, format="lighthill model"), "its \"format\" is 'lighthill model'"),
    (lambda d: dict(d, version=2), "recording version 2"),
    (lambda d: {k: v for k, v in d.items() if k != "thrust"}, "no 'thrust'"),
    (lambda d: dict(d, frames=3), "\"frames\" is 3 but \"t\" has 6 times"),
    (lambda d: dict(d, vertices=2), "\"vertices\" is 2 but each row"),
    (lambda d: dict(d, x=d["x"][:-1]), "cannot reshape|x"),
    (lambda d: dict(d, y=[[None] * d["vertices"]] * d["frames"]), r"y\[0, 0\] is nan"),
    (lambda d: dict(d, fps=0), "'fps' is 0.0, not a positive number"),
    (lambda d: dict(d, model=3), "'model' is 3, not a string"),
    (lambda d: dict(d, gait={"freq_hz": 1}), "\"gait\" is not an object"),
    (lambda d: dict(d, periods=[{"k": 0}]), "not a whole recording \\(KeyError"),
    (lambda d: dict(d, t="abc"), "r.json: "),
])
def test_bad_files(model, tmp_path, edit, msg):
    p = tmp_path / "r.json"
    v = edit(_good(model))
    p.write_bytes(v if isinstance(v, bytes) else json.dumps(v).encode())
    with pytest.raises(ValueError, match=msg) as e:
        lh.load_recording(p)
    assert str(e.value).startswith(str(p) + ": ")


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.json"):
        lh.load_recording(tmp_path / "nope.json")
