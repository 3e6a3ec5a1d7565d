# SPDX-License-Identifier: MIT
"""Plot a calibration (lighthill fit, docs/fit.md) into a PNG: one column of panels per measured
quantity, the top panel the measured values (error bars: their sigmas, when given) and the
fitted ones against the row, the bottom one the weighted residuals (fitted - measured) / sigma.

    import lighthill as lh
    from lighthill import fitplot
    r = lh.fit(lh.Model.amphibot3(), "tank.csv", {"fluid.cd": (0.5, 5)})
    fitplot.plot(r, "fit.png")

    python3 -m lighthill.fitplot FIT.json --out fit.png [--size WxH]

FIT.json is `lighthill fit --json`'s output ('-': stdin); `lighthill fit --plot fit.png` runs
this module on it. The default size is 480 pixels wide per measured quantity, 600 high.
"""
import argparse
import json
import math
import sys

import numpy as np

from .animate import RenderError, _inches, _size

QUANTITIES = (("speed_mps", "speed", "m/s"), ("max_motor_torque_nm", "peak motor torque", "N m"),
              ("radius_m", "turning radius", "m"), ("power_motor_w", "mean motor power", "W"),
              ("cost_of_transport", "cost of transport", "-"))


def _columns(result):
    """(rows' labels, [(name, label, unit, measured, sigma or None, fitted, residual)], title,
    the rows' axis name)
    from a FitResult (lighthill.fit) or the parsed JSON of `lighthill fit --json`."""
    if "residuals" not in result:
        raise ValueError("not a fit result (it has no \"residuals\")")
    res = result["residuals"]
    if isinstance(res, dict):  # a FitResult: numpy columns as --out's CSV
        n = len(res["freq_hz"])
        lines = res.get("line") is not None
        labels = list(res["line"]) if lines else list(range(1, n + 1))
        cols = [(q, lab, u, np.asarray(res[q], float),
                 np.asarray(res["sigma_" + q], float) if result["weighted"] else None,
                 np.asarray(res["fitted_" + q], float), np.asarray(res["residual_" + q], float))
                for q, lab, u in QUANTITIES if q in res]
        names, values, ses = result["names"], list(result["value"]), list(result["se"])
    else:  # the JSON: a list of rows
        lines = bool(res) and "line" in res[0]
        labels = [r.get("line", i + 1) for i, r in enumerate(res)]
        cols = []
        for q, lab, u in QUANTITIES:
            if not res or q not in res[0]:
                continue

            def get(k):
                return np.array([np.nan if r[q].get(k) is None else r[q][k] for r in res], float)

            sig = get("sigma") if result.get("weighted") and "sigma" in res[0][q] else None
            cols.append((q, lab, u, get("measured"), sig, get("fitted"), get("residual")))
        names = [v["key"] for v in result["values"]]
        values = [v["value"] for v in result["values"]]
        ses = [np.nan if v["se"] is None else v["se"] for v in result["values"]]
    if not cols:
        raise ValueError("the fit result has no measured quantity")
    parts = ["%s = %.6g +- %.2g" % (k, v, s if s is not None else math.nan)
             for k, v, s in zip(names, values, ses)]
    chi = result.get("chi2_reduced")
    title = ", ".join(parts) + ("; reduced chi-square %.3g" % chi if chi is not None else "")
    return labels, cols, title, "line of the data file" if lines else "row"


def plot(result, path, size=None):
    """Write the PNG `path` of a fit result (a FitResult or the JSON of `lighthill fit
    --json`, parsed or its text); size (w, h) pixels, default 480 per quantity by 600."""
    if isinstance(result, (str, bytes)):
        result = json.loads(result)
    labels, cols, title, xname = _columns(result)
    w, h = size or (480 * len(cols), 600)
    try:
        import matplotlib
        matplotlib.use("Agg")
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as e:
        raise RenderError("a fit plot needs matplotlib (Debian: apt-get install "
                          "python3-matplotlib): %s" % e) from None
    dpi = 100
    fig = Figure(figsize=(_inches(w, dpi), _inches(h, dpi)), dpi=dpi)
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, len(cols), squeeze=False, sharex="col",
                        gridspec_kw={"height_ratios": [2, 1]})
    x = np.arange(1, len(labels) + 1)
    for c, (q, lab, unit, m, sig, f, r) in enumerate(cols):
        top, bot = axes[0][c], axes[1][c]
        ok = np.isfinite(m)
        top.errorbar(x[ok], m[ok], yerr=None if sig is None else sig[ok], fmt="o", ms=4,
                     color="k", capsize=3, label="measured" + (" +- sigma" if sig is not None
                                                              else ""))
        top.plot(x[ok], f[ok], "x", ms=7, color="#d62728", label="fitted")
        top.set_ylabel("%s (%s)" % (lab, unit))
        top.legend(fontsize=8)
        bot.axhline(0, color="0.6", lw=0.8)
        bot.bar(x[ok], r[ok], color="#1f77b4", width=0.6)
        bot.set_ylabel("residual / sigma" if sig is not None else "residual (%s)" % unit)
        bot.set_xlabel(xname)
        if len(x) <= 30:
            bot.set_xticks(x)
            bot.set_xticklabels([str(v) for v in labels], fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(path, format="png", dpi=dpi)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m lighthill.fitplot",
                                 description="Plot a lighthill fit result (JSON; '-': stdin).")
    ap.add_argument("result", nargs="?", default="-", help="lighthill fit --json output")
    ap.add_argument("--out", required=True, help="FILE.png")
    ap.add_argument("--size", type=_size, help="WxH pixels (480 per quantity x 600)")
    a = ap.parse_args(argv)
    prog = "lighthill fit --plot"
    try:
        text = sys.stdin.read() if a.result == "-" else open(a.result, encoding="utf-8").read()
        result = json.loads(text)
    except (OSError, ValueError) as e:
        print("%s: reading the fit result %s: %s" % (prog, a.result, e), file=sys.stderr)
        return 2
    try:
        plot(result, a.out, a.size)
    except (ValueError, KeyError, TypeError) as e:
        print("%s: %s" % (prog, e), file=sys.stderr)
        return 2
    except RenderError as e:
        print("%s: %s" % (prog, e), file=sys.stderr)
        return 1
    except OSError as e:
        print("%s: writing %s: %s" % (prog, a.out, e), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
