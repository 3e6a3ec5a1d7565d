# SPDX-License-Identifier: MIT
"""Recordings as files: what lighthill.record returns (RecordingResult) saved to the recording
JSON of `lighthill view --recording` and `lighthill animate` (docs/file-formats.md, Recordings;
written by the library's one writer, lh_recording_json, through lighthill.animate.to_json), and
load_recording, which reads such a file back into the same structure."""
import json
import math
import os

from ._results import Result

# the keys of lighthill.record's result (z: a 3-D model only), their kinds
_STR = ("format", "model", "status")
_INT = ("version", "frames", "vertices")
_FLOAT = ("body_length", "dt", "duration", "t_end", "interval", "fps", "speed")
_GAIT_FLOAT = ("freq_hz", "amp_deg", "waves", "turn", "ramp_s")


class RecordingResult(Result):
    """What lighthill.record returns and load_recording reads: the fields of the recording JSON
    (docs/file-formats.md, Recordings) with numpy arrays t (n,), x, y (and z) (n, vertices),
    thrust (n, 4, 2); NaN where the JSON has null. save(path) writes the file, load(path) reads
    one."""

    def save(self, path):
        """Write this recording to path ("-": stdout) as the recording JSON, through the
        library's writer (lh_recording_json, every number in full precision: load_recording
        reads back the same doubles). `lighthill animate`'s renderer (python3 -m
        lighthill.animate FILE.json --out swim.gif) and the viewer read it. Returns path."""
        from . import animate
        animate.save(self, os.fspath(path) if path != "-" else path)
        return path

    @classmethod
    def load(cls, path, run=0):
        """load_recording(path, run)."""
        return load_recording(path, run)


def _nan(v):
    return float("nan") if v is None else float(v)


def _int(s):
    """A JSON integer; "-0" (the writer's -0.0, a thrust component at rest) stays -0.0."""
    return -0.0 if s == "-0" else int(s)


def _fail(path, what):
    raise ValueError("%s: %s" % (path, what)) from None


def from_dict(d, path="recording", run=0):
    """A RecordingResult from the parsed JSON d (a recording, or the several-gait form
    {"runs": [...]}: run picks one); ValueError starting with path for anything that is not a
    whole recording of this version."""
    if not isinstance(d, dict):
        _fail(path, "not a lighthill recording (a JSON %s, not an object)" % type(d).__name__)
    if d.get("format") != "lighthill recording":
        _fail(path, "not a lighthill recording (its \"format\" is %r, not \"lighthill "
                    "recording\")" % (d.get("format"),))
    if d.get("version") != 1:
        _fail(path, "recording version %r (this lighthill reads version 1)" % (d.get("version"),))
    if "runs" in d:
        runs = d["runs"]
        if not isinstance(runs, list) or not runs:
            _fail(path, "\"runs\" is not a list of recordings")
        if isinstance(run, bool) or not isinstance(run, int) or not 0 <= run < len(runs):
            _fail(path, "run %r: the file holds %d recordings (0 to %d)" % (run, len(runs),
                                                                           len(runs) - 1))
        d = runs[run]
        if not isinstance(d, dict):
            _fail(path, "runs[%d] is not an object" % run)
        d = dict(d, format=d.get("format", "lighthill recording"), version=d.get("version", 1))
    from . import animate
    need = _STR + _INT + _FLOAT + ("gait", "t", "x", "y", "thrust", "periods")
    missing = [k for k in need if k not in d]
    if missing:
        _fail(path, "not a whole recording: no %s" % ", ".join(repr(k) for k in missing))
    try:
        a = animate.from_json(d)  # the arrays, their shapes and finiteness
    except (ValueError, TypeError, IndexError) as e:
        _fail(path, str(e))
    out = RecordingResult()
    try:
        for k in ("format", "version", "model", "body_length"):
            out[k] = d[k]
        g = d["gait"]
        if not isinstance(g, dict) or any(k not in g for k in _GAIT_FLOAT + ("controller",)):
            _fail(path, "\"gait\" is not an object with %s and controller"
                  % ", ".join(_GAIT_FLOAT))
        out["gait"] = {k: (_nan(v) if k in _GAIT_FLOAT else v) for k, v in g.items()}
        for k in ("dt", "duration", "t_end", "interval", "fps", "speed", "status", "frames",
                  "vertices"):
            out[k] = d[k]
        for k in _STR:
            if not isinstance(out[k], str):
                _fail(path, "%r is %r, not a string" % (k, out[k]))
        for k in _INT:
            v = out[k]
            if isinstance(v, bool) or not isinstance(v, int):
                _fail(path, "%r is %r, not an integer" % (k, v))
        for k in _FLOAT:
            out[k] = _nan(out[k])
        out["t"], out["x"], out["y"], out["thrust"] = a["t"], a["x"], a["y"], a["thrust"]
        if a.get("z") is not None:
            out["z"] = a["z"]
        per = d["periods"]
        if not isinstance(per, list):
            _fail(path, "\"periods\" is not a list")
        out["periods"] = [{"k": int(p["k"]), "t_end": _nan(p["t_end"]), "speed": _nan(p["speed"])}
                          for p in per]
    except (KeyError, TypeError, ValueError) as e:
        if str(e).startswith(str(path) + ":"):
            raise
        _fail(path, "not a whole recording (%s: %s)" % (type(e).__name__, e))
    n = out["t"].shape[0]
    if out["frames"] != n:
        _fail(path, "\"frames\" is %d but \"t\" has %d times" % (out["frames"], n))
    if out["vertices"] != out["x"].shape[1]:
        _fail(path, "\"vertices\" is %d but each row of \"x\" has %d" % (out["vertices"],
                                                                       out["x"].shape[1]))
    for k in ("body_length", "dt", "duration", "interval", "fps"):
        if not (math.isfinite(out[k]) and out[k] > 0):
            _fail(path, "%r is %r, not a positive number" % (k, out[k]))
    return out


def load_recording(path, run=0):
    """Read a recording JSON file (what RecordingResult.save, lighthill.animate.save or
    `lighthill view --recording FILE.json` wrote; "-": stdin) back into the structure
    lighthill.record returns (a RecordingResult: numpy arrays, NaN for the JSON's null). A
    several-gait file (`view --also`, {"runs": [...]}) gives its recording run. OSError when the
    file cannot be read; ValueError naming the file and what is wrong for anything else (not
    UTF-8, not JSON, not a recording, a missing key, shapes that disagree, a coordinate that is
    not a finite number)."""
    import sys
    name = "<stdin>" if path == "-" else os.fspath(path)
    try:
        if path == "-":
            text = sys.stdin.read()
        else:
            with open(name, "rb") as f:
                text = f.read().decode("utf-8")
    except UnicodeDecodeError as e:
        _fail(name, "not UTF-8 text (byte %d)" % e.start)
    try:
        d = json.loads(text, parse_int=_int)
    except json.JSONDecodeError as e:
        _fail(name, "not JSON (line %d, column %d: %s)" % (e.lineno, e.colno, e.msg))
    except RecursionError:
        _fail(name, "not a lighthill recording (JSON nested too deep)")
    return from_dict(d, name, run)

