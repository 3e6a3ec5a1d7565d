# SPDX-License-Identifier: MIT
"""fit: model values calibrated to measurements (lh_fit, docs/fit.md)."""
import ctypes
import math
import os
import re
import warnings
from ctypes import POINTER, byref

import numpy as np

from . import _lib as L
from ._errors import GaitError, ModelError
from ._common import (_C_LONG, _check, _cstr, _errbuf, _errbuf_of, _finite, _integer, _raise,
                      _status_text, _text)
from ._results import Result
from ._model import _gait_arg, _model_arg, _run_opts


# ---- calibration --------------------------------------------------------------------------------
class FitResult(Result):
    """What fit() found (the keys of `lighthill fit --json`, docs/fit.md): names (the fitted
    model keys, in the order given), params ({key: fitted value}), value, se, start, lo, hi
    (numpy arrays in the keys' order), at_bound (bool array), covariance and correlation
    (npar x npar arrays), chi2, chi2_start, chi2_reduced, dof, weighted, rows, measurements,
    simulations, evaluations, jacobians, converged, info, singular_values, identifiable,
    identifiability (the warning in words, None when identifiable), weakest_combination, and
    residuals: a dict of numpy columns,
    one entry per row, as `lighthill fit --out`'s CSV (line, freq_hz, amp_deg, waves, turn,
    duration_s, the data's pitch and roll law columns, then per measured quantity <name>,
    sigma_<name>, fitted_<name>, residual_<name>)."""


_FIT_GAIT = ("freq_hz", "amp_deg", "waves", "turn", "duration_s")
# a 3-D model's pitch and roll laws (docs/3d.md, Gaits): the Gait's fields of the same names
_FIT_LAWS = ("pitch_amp_deg", "pitch_waves", "pitch_offset_deg", "pitch_phase_deg",
             "roll_amp_deg", "roll_waves", "roll_offset_deg", "roll_phase_deg")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")


def _fit_quantities():
    return [L.lh_fit_quantity_name(q).decode() for q in range(L.LH_FIT_NQ)]


def _fit_columns_known():
    q = _fit_quantities()
    return ("unknown column (gait: freq_hz, amp_deg, waves, turn, duration_s; a 3-D model's: %s; "
            "measured: %s; sigma_<measured>)" % (", ".join(_FIT_LAWS), ", ".join(q)))


def _fit_csv(path):
    """The columns of a fit data file (as `lighthill fit --data` reads it: docs/fit.md) and each
    row's line; ValueError naming the file, the line and the column."""
    name = os.fspath(path)
    try:
        with open(name, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise ValueError("data: %s: %s" % (name, e.strerror or e)) from None
    if b"\0" in raw:
        raise ValueError("data: %s: a NUL byte: not a text CSV" % name)
    text = raw.decode("utf-8", "replace")
    header, cols, lines, hline = None, None, [], 0
    for lineno, line in enumerate(text.split("\n"), 1):
        if not line.strip(" \t\r") or line.lstrip(" \t\r").startswith("#"):
            continue
        fields = [x.strip(" \t\r") for x in line.split(",")]
        if header is None:
            header, hline = fields, lineno
            for c, h in enumerate(header):
                if not _fit_column_ok(h):
                    raise ValueError("data: %s: line %d: column %d '%s': %s"
                                     % (name, lineno, c + 1, h, _fit_columns_known()))
                if header.index(h) != c:
                    raise ValueError("data: %s: line %d: column %d '%s' is given twice"
                                     % (name, lineno, c + 1, h))
            cols = {h: [] for h in header}
            continue
        if len(fields) != len(header):
            raise ValueError("data: %s: line %d: %s fields (the header has %d)"
                             % (name, lineno, "too few" if len(fields) < len(header)
                                else "too many", len(header)))
        for c, (h, x) in enumerate(zip(header, fields)):
            if not _NUMBER.match(x):
                raise ValueError("data: %s: line %d: column %d (%s): '%s' is not a finite number"
                                 % (name, lineno, c + 1, h, x[:60]))
            cols[h].append(float(x))
        lines.append(lineno)
    if header is None:
        raise ValueError("data: %s: empty: no header line" % name)
    if not lines:
        raise ValueError("data: %s: no measured rows after the header" % name)
    return ({h: np.array(v) for h, v in cols.items()}, lines, "%s: " % name,
            "%s: line %d: " % (name, hline))


def _fit_column_ok(h):
    q = _fit_quantities()
    return (h in _FIT_GAIT or h in _FIT_LAWS or h in q
            or (h.startswith("sigma_") and h[6:] in q))


def _fit_data(data):
    """(columns, lines or None, the prefix of messages, that of the header's) from a CSV path
    or columns."""
    if isinstance(data, (str, bytes, os.PathLike)):
        return _fit_csv(data)
    if isinstance(data, np.ndarray) and data.dtype.names:
        cols = {k: data[k] for k in data.dtype.names}
    elif hasattr(data, "keys"):
        cols = {k: data[k] for k in data.keys()}
    else:
        raise TypeError("data: expected a CSV path, a dict of columns or a structured array, got "
                        "%s" % type(data).__name__)
    out, n = {}, None
    for k, v in cols.items():
        if not isinstance(k, str) or not _fit_column_ok(k):
            raise ValueError("data: column %r: %s" % (k, _fit_columns_known()))
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("data: column %s: not numbers" % k) from None
        if a.ndim != 1:
            raise ValueError("data: column %s: expected one value per row (1-D), got shape %s"
                             % (k, a.shape))
        if n is not None and len(a) != n:
            raise ValueError("data: column %s has %d rows, the others %d" % (k, len(a), n))
        n = len(a)
        bad = np.flatnonzero(~np.isfinite(a))
        if len(bad):
            raise ValueError("data: column %s: row %d: %r is not a finite number"
                             % (k, bad[0] + 1, a[bad[0]]))
        out[k] = a
    if n is None:
        raise ValueError("data: no columns")
    if n == 0:
        raise ValueError("data: no rows")
    return out, None, "", ""


def _fit_where(lines, prefix, i):
    return "%sline %d" % (prefix, lines[i]) if lines else "row %d" % (i + 1)


def fit(model, data, params, gait=None, duration=10.0, dt=5e-4, stop_distance=0.0,
        integrator="rk4", rtol=None, atol=None, max_sims=None, ftol=None, xtol=None,
        fd_step=None, rcond=None, threads=None):
    """Fit numeric model values to measured runs (lh_fit, as `lighthill fit`; docs/fit.md):
    weighted nonlinear least squares by MINPACK's Levenberg-Marquardt, each residual a run from
    rest of a row's gait.

    data: the path of a CSV as `lighthill fit --data` reads, or columns of the same names (a dict
    of 1-D arrays, a structured array, a pandas DataFrame): freq_hz, amp_deg, waves, turn
    (required), duration_s (optional, else `duration`), a 3-D model's pitch and roll laws
    (optional: pitch_amp_deg, pitch_waves, pitch_offset_deg, pitch_phase_deg, roll_amp_deg,
    roll_waves, roll_offset_deg, roll_phase_deg, as Gait's fields; refused, naming the column,
    for a model without pitch or roll motors), one or more measured quantities
    (speed_mps, max_motor_torque_nm, radius_m, power_motor_w, cost_of_transport) and optional
    sigma_<name> (all measured or none). params: {"fluid.cd": (lo, hi), "fluid.cm": (lo, hi,
    start), ...}, model-file keys in their SI units; without a start, the model's value. gait:
    the rows' other gait values (ramp, controller, 3-D laws; default the model's). The runs:
    duration, dt, stop_distance (default 0: never, as the CLI), integrator, rtol, atol. The
    search: max_sims, ftol, xtol, fd_step, rcond (None: the CLI's defaults). Bit for bit the same
    whatever threads is.

    Returns a FitResult; warns (RuntimeWarning) when the values are not identifiable from the
    data or the fit did not converge. ValueError/TypeError for bad data or params (naming the
    line or row and the column), ModelError for a key the model refuses, GaitError for a row the
    model refuses, DivergedError or LighthillError when a run fails at the start or in a
    Jacobian, RuntimeError when the library was built without cminpack."""
    model = _model_arg(model)
    if not L.lh_fit_available():
        raise RuntimeError("lighthill: this liblighthill was built without cminpack "
                           "(libcminpack-dev)")
    cols, lines, prefix, hprefix = _fit_data(data)
    names = _fit_quantities()
    for k in _FIT_GAIT[:4]:
        if k not in cols:
            raise ValueError("data: %sthe column %s is missing (the gait needs freq_hz, amp_deg, "
                             "waves, turn)" % (hprefix, k))
    for nm in names:
        if "sigma_" + nm in cols and nm not in cols:
            raise ValueError("data: %ssigma_%s without a %s column" % (hprefix, nm, nm))
    measured = [q for q, nm in enumerate(names) if nm in cols]
    if not measured:
        raise ValueError("data: %sno measured column (%s)" % (hprefix, ", ".join(names)))
    if not isinstance(params, dict) or not params:
        raise ValueError("params: nothing to fit: give {key: (lo, hi)} or {key: (lo, hi, start)}, "
                         "e.g. {'fluid.cd': (0.5, 4)}")
    if len(params) > L.LH_FIT_MAXPAR:
        raise ValueError("params: at most %d values, got %d" % (L.LH_FIT_MAXPAR, len(params)))
    p = L.lh_fit_problem_default()
    keys = []
    for key, rng in params.items():
        if not isinstance(key, str):
            raise TypeError("params: key %r: expected a str (a model-file key)" % (key,))
        kb = _cstr("params: key", key)
        if not kb or len(kb) >= L.LH_FIT_KEYLEN:
            raise ValueError("params: key %r is empty or too long" % (key,))
        if isinstance(rng, (str, bytes)) or np.ndim(rng) != 1 or len(rng) not in (2, 3):
            raise ValueError("params: %s: %r is not (lo, hi) or (lo, hi, start)" % (key, rng))
        lo = _finite("params: %s: lo" % key, rng[0])
        hi = _finite("params: %s: hi" % key, rng[1])
        if not lo < hi:
            raise ValueError("params: %s: the range (%g, %g) needs lo < hi" % (key, lo, hi))
        x0 = float("nan")
        if len(rng) == 3:
            x0 = _finite("params: %s: start" % key, rng[2])
            if not lo <= x0 <= hi:
                raise ValueError("params: %s: the start %g is outside [%g, %g]" % (key, x0, lo, hi))
        v = p.par[p.npar]
        v.key, v.lo, v.hi, v.x0 = kb, lo, hi, x0
        p.npar += 1
        keys.append(key)
    n = len(cols["freq_hz"])
    if n > L.LH_FIT_MAXROWS:
        raise ValueError("data: %s%d rows: at most %d" % (prefix, n, L.LH_FIT_MAXROWS))
    base = _gait_arg(model, gait)._c()
    for k in _FIT_LAWS:  # a pitch (roll) law only for a model with such motors, as the CLI
        if k in cols:
            probe = L.lhGait.from_buffer_copy(base)
            for f in _FIT_LAWS:
                setattr(probe, f.replace("_deg", ""), 0.0)
            setattr(probe, k.replace("_deg", ""), 1.0)
            if L.lh_gait_model_check(model._p, byref(probe), None, 0):
                law = k.split("_")[0]
                col = "column %d" % (list(cols).index(k) + 1) if lines else "column"
                raise ValueError("data: %s%s '%s': a %s law, but the model %s has no %s motor "
                                 "(no joint axis along %s; docs/3d.md): the column is for a 3-D "
                                 "model such as models/eel3d.json"
                                 % (hprefix, col, k, law, model.name, law,
                                    "y" if law == "pitch" else "x"))
    rows = (L.lhFitRow * n)()
    nan = float("nan")
    for i in range(n):
        r = rows[i]
        g = L.lhGait.from_buffer_copy(base)
        g.freq = cols["freq_hz"][i]
        g.amp = cols["amp_deg"][i] * math.pi / 180.0  # as the CLI converts amp_deg
        g.waves = cols["waves"][i]
        g.turn = cols["turn"][i]
        for k in _FIT_LAWS:  # degrees but for the waves, as the CLI converts them
            if k in cols:
                v = cols[k][i]
                setattr(g, k.replace("_deg", ""), v if k.endswith("waves") else v * math.pi / 180.0)
        r.gait = g
        if "duration_s" in cols:
            d = cols["duration_s"][i]
            if not d > 0:
                raise ValueError("data: %s: column duration_s: %g s must be > 0"
                                 % (_fit_where(lines, prefix, i), d))
            r.duration = d
        for q, nm in enumerate(names):
            r.value[q] = cols[nm][i] if nm in cols else nan
            s = cols["sigma_" + nm][i] if "sigma_" + nm in cols else nan
            if not math.isnan(s) and not s > 0:
                raise ValueError("data: %s: column sigma_%s: %g must be > 0"
                                 % (_fit_where(lines, prefix, i), nm, s))
            r.sigma[q] = s
    p.nrow = n
    p.rows = ctypes.cast(rows, POINTER(L.lhFitRow))
    p.run = _run_opts(duration, dt, stop_distance, integrator, rtol, atol)
    if max_sims is not None:
        p.max_sims = _integer("max_sims", max_sims, 1, L.LH_FIT_MAXSIMS, ctype=_C_LONG)
    for name, val, hi in (("ftol", ftol, 1), ("xtol", xtol, 1), ("fd_step", fd_step, 0.1),
                          ("rcond", rcond, 1)):
        if val is not None:
            x = _finite(name, val)
            if not 0 < x < hi:
                raise ValueError("%s: %g must be in (0, %g)" % (name, x, hi))
            setattr(p, name, x)
    p.threads = 0 if threads is None else _integer("threads", threads, 1, 4096)

    def where(msg):  # the library's "row N: ..." as the CSV's line
        m = re.match(r"row (\d+): ", msg)
        if m and lines and 1 <= int(m.group(1)) <= n:
            return "%sline %d: %s" % (prefix, lines[int(m.group(1)) - 1], msg[m.end():])
        return msg[5:] if msg.startswith("fit: ") else msg

    err = _errbuf()
    st = L.lh_fit_check(model._p, byref(p), err, len(err))
    if st:
        raw = _text(err) or _status_text(st)
        if raw.startswith("row "):  # a row the model refuses: its line or row named
            raise GaitError("data: " + where(raw), st)
        _check(st, _errbuf_of(where(raw)), ModelError)
    res = L.lhFitResult()
    fitted = np.full(n * L.LH_FIT_NQ, np.nan)
    err = _errbuf()
    st = L.lh_fit(model._p, byref(p), L.FIT_FN(), None, byref(res),  # FIT_FN(): NULL
                  fitted.ctypes.data, err, len(err))
    if st:
        _raise(st, where(_text(err)), arg_error=ModelError)
    fitted = fitted.reshape(n, L.LH_FIT_NQ)
    k = p.npar
    weighted = bool(res.weighted)
    resid = Result(line=np.array(lines if lines else [], dtype=int) if lines else None,
                   freq_hz=cols["freq_hz"].copy(), amp_deg=cols["amp_deg"].copy(),
                   waves=cols["waves"].copy(), turn=cols["turn"].copy(),
                   duration_s=np.array([rows[i].duration if rows[i].duration > 0
                                        else p.run.duration for i in range(n)]))
    for law in _FIT_LAWS:  # the law columns the data have, as --out's
        if law in cols:
            resid[law] = cols[law].copy()
    for q in measured:
        nm = names[q]
        m = cols[nm].copy()
        s = cols["sigma_" + nm].copy() if weighted else np.ones(n)
        f = fitted[:, q].copy()
        resid[nm], resid["sigma_" + nm], resid["fitted_" + nm] = m, s, f
        resid["residual_" + nm] = (f - m) / s
    arr = lambda a: np.array([a[i] for i in range(k)])  # noqa: E731
    mat = lambda a: np.array([[a[i * k + j] for j in range(k)] for i in range(k)])  # noqa: E731
    out = FitResult(
        names=keys, params={key: res.x[i] for i, key in enumerate(keys)}, value=arr(res.x),
        se=arr(res.se), start=arr(res.x0), lo=np.array([p.par[i].lo for i in range(k)]),
        hi=np.array([p.par[i].hi for i in range(k)]),
        at_bound=np.array([bool(res.at_bound[i]) for i in range(k)]),
        covariance=mat(res.cov), correlation=mat(res.corr), chi2=res.chi2,
        chi2_start=res.chi2_start, chi2_reduced=res.chi2_red, dof=int(res.nres - k),
        weighted=weighted, rows=n, measurements=int(res.nres), simulations=int(res.sims),
        evaluations=int(res.evaluations), jacobians=int(res.jacobians),
        converged=bool(res.converged), info=_text(res.info_text),
        singular_values=arr(res.sv), identifiable=bool(res.identifiable),
        identifiability=None if res.identifiable else _text(res.identifiability),
        weakest_combination=arr(res.null_vec), residuals=resid)
    if not out.identifiable:
        warnings.warn("lighthill.fit: " + out.identifiability, RuntimeWarning, stacklevel=2)
    if not out.converged:
        warnings.warn("lighthill.fit: " + out.info, RuntimeWarning, stacklevel=2)
    return out
