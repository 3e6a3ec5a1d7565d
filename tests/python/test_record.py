# SPDX-License-Identifier: MIT
"""lighthill.record (lh_record) and the renderer lighthill.animate: the recording is the one
`lighthill view` embeds, frames at the requested times, and render writes the frames asked for."""
import json
import math
import os
import re

import numpy as np
import pytest

import lighthill as lh
from lighthill import animate


def _page_json(path):
    html = open(path, encoding="utf-8").read()
    m = re.search(r'<script id="lh-data" type="application/json">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))


def test_record_is_the_cli_recording(model, cli, tmp_path):
    r = lh.record(model, lh.Gait(freq=1.2, amp_deg=30), duration=3, fps=20)
    page = tmp_path / "v.html"
    cli("view", "--out", page, "--duration", 3, "--fps", 20, "--freq", 1.2, "--amp", 30, "--quiet")
    d = _page_json(page)
    assert r.frames == d["frames"] == 61 and r.vertices == d["vertices"]
    assert r.speed == d["speed"] and r.status == d["status"] == "ok"
    # the page writes %.6g: the same numbers to that precision
    np.testing.assert_allclose(r.t, d["t"], rtol=1e-5, atol=0)
    np.testing.assert_allclose(r.x, d["x"], rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(r.y, d["y"], rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(r.thrust.reshape(-1, 8), d["thrust"], rtol=1e-4, atol=1e-9)
    assert [p["k"] for p in r.periods] == [p["k"] for p in d["periods"]] == [0, 1, 2]
    # the loaded page is the same shape as the Python recording
    j = animate.from_json(d)
    assert j["x"].shape == r.x.shape and j["thrust"].shape == r.thrust.shape


def test_record_frames_and_swim(model):
    r = lh.record(model, duration=2, fps=10)
    assert r.frames == 21 and r.t.shape == (21,) and r.x.shape == (21, r.vertices)
    assert np.all(np.abs(r.t - np.arange(21) / 10) <= 2.5e-4 + 1e-12)
    s = lh.swim(model, duration=2)
    assert r.speed == s.speed_mps  # the same run
    assert r.x[-1, 0] < r.x[0, 0] - 0.3  # head first along -x


@pytest.mark.parametrize("fps", [float("nan"), float("inf"), 0, -1, 241, 1e308])
def test_record_bad_fps(model, fps):
    with pytest.raises(lh.GaitError, match="fps"):
        lh.record(model, duration=1, fps=fps)


def test_record_fps_under_dt(model):
    with pytest.raises(lh.GaitError, match="fps"):
        lh.record(model, duration=1, dt=0.005, fps=240)


def test_from_json_refuses_other_json():
    with pytest.raises(ValueError, match="not a lighthill recording"):
        animate.from_json('{"format": "lighthill-model"}')


def test_render_gif(model, tmp_path):
    pytest.importorskip("matplotlib")
    Image = pytest.importorskip("PIL.Image")
    r = lh.record(model, duration=1, fps=6)
    out = tmp_path / "a.gif"
    seen = []
    animate.render(r, out, size=(64, 48), thrust=True, progress=lambda k, n: seen.append((k, n)))
    im = Image.open(out)
    assert im.size == (64, 48) and im.n_frames == r.frames == 7
    assert seen[-1] == (7, 7)


@pytest.mark.parametrize("kw, msg", [(dict(fmt="avi"), "mp4 or gif"),
                                     (dict(size=(8, 8)), "16 to 4096"),
                                     (dict(fmt="mp4", size=(65, 48)), "even"),
                                     (dict(fps=0), "fps")])
def test_render_bad_arguments(model, tmp_path, kw, msg):
    r = lh.record(model, duration=0.5, fps=4)
    with pytest.raises(ValueError, match=msg):
        animate.render(r, tmp_path / "x.gif", **kw)
    assert not os.listdir(tmp_path)


def test_main_bad_recording(tmp_path, capsys):
    p = tmp_path / "bad.json"
    p.write_text("{}")
    assert animate.main([str(p), "--out", str(tmp_path / "x.gif")]) == 2
    assert "not a lighthill recording" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


def test_from_json_several_gaits(cli, tmp_path):
    page = tmp_path / "m.html"
    cli("view", "--out", page, "--duration", 1, "--fps", 10, "--also", "freq=2", "--quiet")
    d = _page_json(page)
    a, b = animate.from_json(d), animate.from_json(d, run=1)
    assert a["gait"]["freq_hz"] == 1 and b["gait"]["freq_hz"] == 2 and b["x"].shape == a["x"].shape
    with pytest.raises(ValueError, match="2 gaits"):
        animate.from_json(d, run=2)


def test_record_3d_side_view(root, cli, tmp_path):
    """A 3-D model's recording has the heights z (the side view), equal to the CLI's page."""
    eel = lh.Model.load(os.path.join(root, "models", "eel3d.json"))
    g = eel.default_gait().replace(pitch_offset_deg=-1.0)
    r = lh.record(eel, g, duration=2, fps=10)
    assert "z" in r and r.z.shape == r.x.shape
    page = tmp_path / "e.html"
    cli("view", "--model", os.path.join(root, "models", "eel3d.json"), "--pitch-offset", -1,
        "--duration", 2, "--fps", 10, "--out", page, "--quiet")
    d = _page_json(page)
    np.testing.assert_allclose(r.z, d["z"], rtol=1e-5, atol=1e-9)
    assert r.z[-1, 0] > r.z[0, 0] + 0.02  # a negative pitch offset climbs
    assert "z" not in lh.record(lh.Model.amphibot3(), duration=1, fps=10)


def test_view_recording_file_is_the_page_json(cli, tmp_path):
    # `lighthill view --recording` writes the very text the page embeds; animate.load reads it
    page, rec = tmp_path / "v.html", tmp_path / "v.json"
    cli("view", "--out", page, "--recording", rec, "--duration", 2, "--fps", 10, "--quiet")
    html = open(page, encoding="utf-8").read()
    m = re.search(r'<script id="lh-data" type="application/json">(.*?)</script>', html, re.S)
    text = open(rec, encoding="utf-8").read()
    assert text == m.group(1)
    a, b = animate.load(str(rec)), animate.from_json(m.group(1))
    for k in ("t", "x", "y", "thrust"):
        assert np.array_equal(a[k], b[k]), k
    assert a["frames"] == 21 and a["periods"] == b["periods"]
    # --recording alone (no page), and on stdout
    alone = tmp_path / "alone.json"
    cli("view", "--recording", alone, "--duration", 2, "--fps", 10, "--quiet")
    assert open(alone, encoding="utf-8").read() == text
    assert cli("view", "--recording", "-", "--duration", 2, "--fps", 10, "--quiet") == text


def test_save_load_round_trip(model, tmp_path, capsys):
    r = lh.record(model, lh.Gait(freq=1.2, amp_deg=30), duration=2, fps=10)
    p = tmp_path / "r.json"
    animate.save(r, str(p))
    b = animate.load(str(p))
    for k in ("t", "x", "y", "thrust"):  # full precision: the same doubles
        assert np.array_equal(b[k], r[k]), k
    for k in ("model", "gait", "dt", "fps", "frames", "vertices", "speed", "status", "periods"):
        assert b[k] == r[k], k
    # the keys in the order of the CLI's recording, one a line
    keys = [ln.split('"')[1] for ln in open(p, encoding="utf-8").read().splitlines()[1:-1]]
    assert keys == [k for k in animate._KEYS if k in r]
    # a list of recordings: the several-gait form; "-": stdout
    animate.save([r, r], str(tmp_path / "two.json"))
    assert np.array_equal(animate.load(str(tmp_path / "two.json"))["x"], r.x)
    assert np.array_equal(animate.from_json(open(tmp_path / "two.json").read(), run=1)["y"], r.y)
    animate.save(r, "-")
    assert animate.from_json(capsys.readouterr().out)["frames"] == r.frames
    with pytest.raises(ValueError, match="not a lighthill recording"):
        animate.save({"format": "lighthill-model"}, str(tmp_path / "bad.json"))


def test_save_short_run_nan_is_null(model, tmp_path):
    r = lh.record(model, duration=0.5, fps=10)  # no full period: speed NaN
    p = tmp_path / "s.json"
    animate.save(r, str(p))
    d = json.load(open(p))
    assert d["speed"] is None and d["status"] == "short"


@pytest.mark.parametrize("bad", ["NaN", "1e999", "null", "-Infinity"])
def test_recording_coordinates_finite(model, tmp_path, capsys, bad):
    """A NaN, null or overflowing coordinate in a recording is refused naming the field and its
    index, by from_json, render and the command (exit 2, no file), not drawn."""
    text = animate.to_json(lh.record(model, duration=1, fps=10))
    d = json.loads(text)
    j = text.index('"x": [[') + len('"x": [[')
    broken = text[:j] + bad + text[text.index(",", j):]
    assert json.loads(broken)["x"][1:] == d["x"][1:] and len(d["x"][0]) > 2
    with pytest.raises(ValueError, match=r"the recording's x\[0, 0\] is"):
        animate.from_json(broken)
    rec = animate.from_json(text)
    rec["y"][2, 3] = np.nan
    with pytest.raises(ValueError, match=r"the recording's y\[2, 3\] is nan"):
        animate.render(rec, str(tmp_path / "x.gif"))
    p = tmp_path / "bad.json"
    p.write_text(broken)
    assert animate.main([str(p), "--out", str(tmp_path / "x.gif")]) == 2
    assert "x[0, 0]" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()
