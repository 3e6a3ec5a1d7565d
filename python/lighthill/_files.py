# SPDX-License-Identifier: MIT
"""The library's file writers and readers from Python: the sweep store (lighthill/sweep_store.h:
the CSV, its metadata and lock, the resume, the rows) behind sweep(out=...), and the recording
JSON (lh_recording_json) behind lighthill.animate.to_json and save. One writer and one reader of
each file, shared with the CLI (docs/api.md, Files)."""
import ctypes
import os
from ctypes import POINTER, Structure, byref, c_char_p, c_double, c_int, c_long, c_size_t, c_void_p

import numpy as np

from . import _lib as L
from ._errors import OptionError


class lhSweepSpec(Structure):
    _fields_ = [("values", c_void_p * 4), ("n", c_int * 4), ("base", L.lhGait),
                ("run", L.lhRunOpts), ("head_speed", c_int), ("name", c_char_p),
                ("option", c_char_p), ("on_temp", c_void_p), ("temp_user", c_void_p)]


class lhSweepStoreInfo(Structure):
    _fields_ = [("cells", c_long), ("todo", c_long), ("resumed", c_long),
                ("duplicates", c_long), ("written", c_long), ("failed", c_long),
                ("dropped_bytes", c_size_t), ("dim3", c_int)]


class lhRecordingInfo(Structure):
    _fields_ = [("model", c_char_p), ("body_length", c_double), ("freq_hz", c_double),
                ("amp_deg", c_double), ("waves", c_double), ("turn", c_double),
                ("ramp_s", c_double), ("cpg", c_int), ("dt", c_double), ("duration", c_double),
                ("t_end", c_double), ("fps", c_double), ("speed", c_double),
                ("rec", POINTER(L.lhRecording))]


for _which, _S in ((23, lhSweepSpec), (24, lhSweepStoreInfo), (25, lhRecordingInfo)):
    if L.lh_sizeof(_which) != ctypes.sizeof(_S):  # (as _lib checks its structs)
        raise ImportError("lighthill: struct %s is %d bytes in %s but %d in the Python binding: "
                          "rebuild both from one source tree"
                          % (_S.__name__, L.lh_sizeof(_which), L.LIBRARY_PATH, ctypes.sizeof(_S)))

_p = L._proto
_P, _E = c_void_p, c_char_p
lh_sweep_store_new = _p("lh_sweep_store_new", c_int, _P, POINTER(lhSweepSpec), POINTER(c_void_p),
                        _E, c_size_t)
lh_sweep_store_open = _p("lh_sweep_store_open", c_int, _P, c_char_p, _E, c_size_t)
lh_sweep_store_todo = _p("lh_sweep_store_todo", c_long, _P, POINTER(c_void_p))
lh_sweep_store_check = _p("lh_sweep_store_check", c_int, _P, _E, c_size_t)
lh_sweep_store_finish = _p("lh_sweep_store_finish", c_int, _P, _E, c_size_t)
lh_sweep_store_row = _p("lh_sweep_store_row", c_char_p, _P, c_long)
lh_sweep_store_info = _p("lh_sweep_store_info", None, _P, POINTER(lhSweepStoreInfo))
lh_sweep_store_close = _p("lh_sweep_store_close", None, _P)
lh_recording_json = _p("lh_recording_json", c_void_p, POINTER(lhRecordingInfo), c_int, c_int,
                       POINTER(c_size_t))
# lh_sweep_store_done as the lhSweepFn that lh_sweep calls (C to C: no Python per gait)
_STORE_DONE = ctypes.cast(L.lib.lh_sweep_store_done, c_void_p)


def _fail(st, err):
    msg = err.value.decode("utf-8", "replace") or L.lh_status_str(st).decode()
    if st == L.LH_ERR_IO:
        raise OSError(msg)
    if st == L.LH_ERR_NOMEM:
        raise MemoryError(msg)
    raise OptionError(msg, st)


def sweep_store(model_p, axes, base, opts, threads, head, out):
    """Run the grid `axes` (four float arrays) of the model (its lhModel pointer) into the CSV
    `out` through the library's store: the lock, the resume (rows already in the file are kept
    and not rerun; its metadata must match), the rows appended as the gaits finish, the finished
    file in grid order; the same files as `lighthill sweep --out`. Returns (rows, info): each
    cell's CSV row (str, without its newline) in grid order, and the lhSweepStoreInfo.
    OptionError when the file is not a resumable sweep of this grid (the message names the file
    and the line), OSError when it is locked or cannot be read or written."""
    if not isinstance(out, (str, bytes, os.PathLike)):
        raise TypeError("out: expected a path, got %s" % type(out).__name__)
    name = os.fsdecode(out)
    if not name:
        raise OptionError("out: the file name is empty")
    if os.path.exists(name) and not os.path.isfile(name):
        raise OptionError("out: '%s' is not a regular file" % name)
    path = os.path.realpath(name)
    vals = [np.ascontiguousarray(a, dtype=float) for a in axes]
    spec = lhSweepSpec(base=base, run=opts, head_speed=int(bool(head)),
                       name=name.encode("utf-8", "surrogateescape"), option=b"out= path")
    for k, a in enumerate(vals):
        spec.values[k] = a.ctypes.data
        spec.n[k] = a.size
    err = ctypes.create_string_buffer(3 * 4096 + 1024)
    store = c_void_p()
    st = lh_sweep_store_new(model_p, byref(spec), byref(store), err, len(err))
    if st:
        _fail(st, err)
    try:
        st = lh_sweep_store_open(store, path.encode("utf-8", "surrogateescape"), err, len(err))
        if st:
            _fail(st, err)
        gaits = c_void_p()
        n = lh_sweep_store_todo(store, byref(gaits))
        serr = ctypes.create_string_buffer(L.LH_ERRLEN)
        sst = L.lh_sweep(model_p, ctypes.cast(gaits, POINTER(L.lhGait)), n, byref(opts), threads,
                         None, _STORE_DONE, store, serr, len(serr))
        st = lh_sweep_store_check(store, err, len(err))
        if st:
            _fail(st, err)
        if sst not in (L.LH_OK, L.LH_ERR_STOPPED):
            _fail(sst, serr)
        st = lh_sweep_store_finish(store, err, len(err))
        if st:
            _fail(st, err)
        info = lhSweepStoreInfo()
        lh_sweep_store_info(store, byref(info))
        rows = [lh_sweep_store_row(store, c).decode().rstrip("\n") for c in range(info.cells)]
        return rows, info
    finally:
        lh_sweep_store_close(store)


def _arr(v, shape):
    a = np.full(shape, np.nan)
    if np.size(v):
        b = np.asarray(v, dtype=float)
        a[tuple(slice(0, s) for s in b.shape)] = b
    return a


def recording_json(runs):
    """The recording JSON (lh_recording_json, every number exact) of the recordings `runs` (dicts
    with the keys of docs/file-formats.md, Recordings: lighthill.record's result or
    animate.from_json's); several give the {"format", "version", "runs"} form."""
    keep, infos = [], (lhRecordingInfo * len(runs))()
    for i, d in enumerate(runs):
        try:
            n, nv = len(d["t"]), int(d["vertices"])
            mx = max(nv, 1, np.shape(d["x"])[1] if np.ndim(d["x"]) == 2 else 0)  # stride
            g = d["gait"]
            t = _arr(d["t"], (max(n, 1),))
            x, y = _arr(d["x"], (max(n, 1), mx)), _arr(d["y"], (max(n, 1), mx))
            z = _arr(d["z"], (max(n, 1), mx)) if d.get("z") is not None else None
            th = _arr(d["thrust"], (max(n, 1), 8))
            per = (L.lhPeriodStat * max(len(d["periods"]), 1))()
            for k, p in enumerate(d["periods"]):
                per[k].k = int(p["k"])
                per[k].t_end = float("nan") if p["t_end"] is None else p["t_end"]
                per[k].speed = float("nan") if p["speed"] is None else p["speed"]
            f = (lambda v: float("nan") if v is None else float(v))
            rec = L.lhRecording(interval=f(d["interval"]), cap=n, t=t.ctypes.data,
                                x=x.ctypes.data, y=y.ctypes.data, thrust=th.ctypes.data,
                                pcap=len(d["periods"]), periods=ctypes.addressof(per), np=nv,
                                n=n, nperiods=len(d["periods"]),
                                z=z.ctypes.data if z is not None else None, stride=mx)
            infos[i] = lhRecordingInfo(
                model=str(d["model"]).encode("utf-8"), body_length=f(d["body_length"]),
                freq_hz=f(g["freq_hz"]), amp_deg=f(g["amp_deg"]), waves=f(g["waves"]),
                turn=f(g["turn"]), ramp_s=f(g["ramp_s"]), cpg=int(g["controller"] == "cpg"),
                dt=f(d["dt"]), duration=f(d["duration"]), t_end=f(d["t_end"]), fps=f(d["fps"]),
                speed=f(d["speed"]), rec=ctypes.pointer(rec))
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError("not a whole lighthill recording (%s: %s)" % (type(e).__name__, e))
        keep.append((t, x, y, z, th, per, rec))
    size = c_size_t()
    p = lh_recording_json(infos, len(runs), 1, byref(size))
    if not p:
        raise MemoryError("lh_recording_json: out of memory")
    try:
        return ctypes.string_at(p, size.value).decode("utf-8")
    finally:
        L.lh_free(p)

