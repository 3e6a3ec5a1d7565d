#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Draw the analogues of the paper's Figs. 7-13 from the CSVs of scripts/reproduce.sh.

usage: /usr/bin/python3 scripts/figures.py DATA_DIR [FIG_DIR]

Reads only the CSVs documented in docs/reproduction.md (sweep_*.csv, midlines_*.csv,
lateral_*.csv, thrust_*.csv, transient_*.csv) and writes PNGs into FIG_DIR (default DATA_DIR),
plus summary.txt: the numbers that docs/reproduction.md quotes.
"""
import csv
import glob
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

L_R = 0.879  # straight length of the built-in AmphiBot III, m (paper: 88.0 cm)
THRUST_NAMES = [("reactive_n", "reactive body", "+", "tab:purple"),
                ("caudal_n", "caudal (reactive)", "--", "tab:red"),
                ("lateral_n", "lateral drag (resistive)", "s", "tab:blue"),
                ("axial_n", "axial friction (resistive)", "o", "tab:green")]


def num(s):
    """A CSV number; empty means not available."""
    return float(s) if s not in ("", None) else math.nan


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def gait_label(r, turn=False):
    s = "ν = %s Hz, A = %s°, k = %s" % (r["freq_hz"], r["amp_deg"], r["waves"])
    if turn:
        s += ", α = %s" % r["turn"]
    return s


def save(fig, figdir, name):
    path = os.path.join(figdir, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("figures.py: wrote", path)


# ---- Fig. 7: speed maps ------------------------------------------------------------------

def grid(rows, key="speed_mps"):
    """{nu: (amps, waves, Z, limited)} with Z[i_amp, i_wave]."""
    out = {}
    for nu in sorted({float(r["freq_hz"]) for r in rows}):
        rr = [r for r in rows if float(r["freq_hz"]) == nu]
        amps = sorted({float(r["amp_deg"]) for r in rr})
        waves = sorted({float(r["waves"]) for r in rr})
        Z = np.full((len(amps), len(waves)), np.nan)
        lim = np.zeros_like(Z, dtype=bool)
        for r in rr:
            i, j = amps.index(float(r["amp_deg"])), waves.index(float(r["waves"]))
            Z[i, j] = num(r[key]) if r["status"] == "ok" else np.nan
            lim[i, j] = r["torque_limited"] == "1"
        out[nu] = (amps, waves, Z, lim)
    return out


def grid_axes(ax, amps, waves):
    """The axes of a speed map: waves across, amplitudes up, one cell each."""
    ax.set_xticks(range(len(waves)))
    ax.set_xticklabels(["%g" % w for w in waves])
    ax.set_yticks(range(len(amps)))
    ax.set_yticklabels(["%g" % a for a in amps])
    ax.set_xlabel("number of waves k")
    ax.set_ylabel("amplitude A (deg)")


def limit_cross(ax, i, j, lw):
    """The white cross of a cell whose peak motor torque exceeds the servo limit."""
    ax.plot([j + 0.12, j + 0.42], [i - 0.42, i - 0.12], color="w", lw=lw)
    ax.plot([j + 0.12, j + 0.42], [i - 0.12, i - 0.42], color="w", lw=lw)


def speed_maps(rows, figdir, name, title, vmax=None):
    G = grid(rows)
    allz = np.concatenate([g[2].ravel() for g in G.values()])
    vmin, vmax = 0.0, vmax or float(np.nanmax(allz))
    ncol = 2 if len(G) > 2 else len(G)
    nrow = (len(G) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol + 1.0, 4.4 * nrow + 0.9),
                             squeeze=False)
    for ax in axes.ravel()[len(G):]:
        ax.set_visible(False)
    for ax, (nu, (amps, waves, Z, lim)) in zip(axes.ravel(), G.items()):
        im = ax.imshow(Z, origin="lower", cmap="viridis", vmin=vmin, vmax=vmax, aspect="auto",
                       extent=(-0.5, len(waves) - 0.5, -0.5, len(amps) - 0.5))
        best = np.unravel_index(np.nanargmax(Z), Z.shape)
        for i in range(len(amps)):
            for j in range(len(waves)):
                if np.isnan(Z[i, j]):
                    ax.text(j, i, "n/a", ha="center", va="center", fontsize=8, color="w")
                    continue
                c = "k" if Z[i, j] > 0.6 * vmax else "w"
                ax.text(j, i + 0.18, "%.2f" % Z[i, j], ha="center", va="center", fontsize=8,
                        color=c, fontweight="bold" if (i, j) == best else "normal")
                if lim[i, j]:
                    limit_cross(ax, i, j, 1.6)
        ax.add_patch(plt.Rectangle((best[1] - 0.5, best[0] - 0.5), 1, 1, fill=False,
                                   ec="r", lw=2))
        grid_axes(ax, amps, waves)
        ax.set_title("ν = %g Hz" % nu)
    fig.subplots_adjust(left=0.08, right=0.86, bottom=0.07, top=0.88, wspace=0.28, hspace=0.3)
    cax = fig.add_axes([0.89, 0.2, 0.02, 0.6])
    cb = fig.colorbar(im, cax=cax)
    cb.set_label("cruising speed (m/s)")
    fig.suptitle(title + "\nred box: fastest gait; white cross: peak motor torque over the last "
                 "period > 0.57 N m (servo limit)", fontsize=10)
    save(fig, figdir, name)
    return G


def saturated_maps(rows, rows_sat, figdir, summary, vmax):
    """Fig. 7d: the forward grid with the servo's limits (--saturate) beside Fig. 7: the speed the
    real servos allow, its loss against the unlimited PD servo and the time spent saturated."""
    G = grid(rows)
    S = grid(rows_sat)
    F = grid(rows_sat, key="saturated_fraction")
    ncol = 2 if len(S) > 2 else len(S)
    nrow = (len(S) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol + 1.0, 4.4 * nrow + 0.9),
                             squeeze=False)
    for ax in axes.ravel()[len(S):]:
        ax.set_visible(False)
    losses = []
    for ax, (nu, (amps, waves, Z, _)) in zip(axes.ravel(), S.items()):
        Z0, lim0 = G[nu][2], G[nu][3]
        Fr = F[nu][2]
        im = ax.imshow(Z, origin="lower", cmap="viridis", vmin=0.0, vmax=vmax, aspect="auto",
                       extent=(-0.5, len(waves) - 0.5, -0.5, len(amps) - 0.5))
        best = np.unravel_index(np.nanargmax(Z), Z.shape)
        for i in range(len(amps)):
            for j in range(len(waves)):
                if np.isnan(Z[i, j]):
                    ax.text(j, i, "n/a", ha="center", va="center", fontsize=8, color="w")
                    continue
                c = "k" if Z[i, j] > 0.6 * vmax else "w"
                loss = 100 * (1 - Z[i, j] / Z0[i, j])
                losses.append((loss, nu, amps[i], waves[j], Fr[i, j], lim0[i, j]))
                ax.text(j, i + 0.18, "%.2f" % Z[i, j], ha="center", va="center", fontsize=8,
                        color=c, fontweight="bold" if (i, j) == best else "normal")
                if Fr[i, j] > 0:
                    ax.text(j, i - 0.2, "%+.0f%% %.0f%%s" % (-loss, 100 * Fr[i, j]),
                            ha="center", va="center", fontsize=6.5, color=c)
                if lim0[i, j]:
                    ax.plot([j - 0.45, j + 0.45, j + 0.45, j - 0.45, j - 0.45],
                            [i - 0.45, i - 0.45, i + 0.45, i + 0.45, i - 0.45], color=c,
                            lw=0.9, ls=":")
        ax.add_patch(plt.Rectangle((best[1] - 0.5, best[0] - 0.5), 1, 1, fill=False,
                                   ec="r", lw=2))
        grid_axes(ax, amps, waves)
        ax.set_title("ν = %g Hz" % nu)
    fig.subplots_adjust(left=0.08, right=0.86, bottom=0.07, top=0.88, wspace=0.28, hspace=0.3)
    cax = fig.add_axes([0.89, 0.2, 0.02, 0.6])
    cb = fig.colorbar(im, cax=cax)
    cb.set_label("cruising speed with saturation (m/s)")
    fig.suptitle("Fig. 7 beside it: the servo's torque limit 0.57 N m enforced (--saturate). "
                 "Small text: speed change against Fig. 7\nand the share of the last period "
                 "saturated (s); dotted: torque-limited in Fig. 7; red box: fastest", fontsize=10)
    save(fig, figdir, "fig07d_speed_maps_saturated.png")
    worst = max(losses)
    nsat = sum(1 for x in losses if x[4] > 0)
    summary.append("saturated forward grid: %d of %d gaits saturate in the last period; speed "
                   "change %+.1f%%..%+.1f%%, worst nu = %g Hz A = %g deg k = %g (%.0f%% of the "
                   "period saturated)" % (nsat, len(losses), -max(x[0] for x in losses),
                                          -min(x[0] for x in losses), worst[1], worst[2],
                                          worst[3], 100 * worst[4]))


def speed_trends(rows, rows_head, rows_noc, figdir):
    G, H, N = grid(rows), grid(rows_head), grid(rows_noc)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    nus = sorted(G)
    amps, waves = G[nus[0]][0], G[nus[0]][1]
    ax = axes[0]
    for i, a in enumerate(amps):
        for j, (k, ls) in enumerate([(0.5, "-"), (1.0, "--")]):
            jj = waves.index(k)
            ax.plot(nus, [G[nu][2][i, jj] for nu in nus], ls, marker="o", color="C%d" % i,
                    label="A = %g°" % a if j == 0 else None)
    ax.set_xlabel("frequency ν (Hz)")
    ax.set_ylabel("cruising speed, earth frame (m/s)")
    ax.set_title("speed against ν (solid k = 0.5, dashed k = 1.0)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax = axes[1]
    for n, nu in enumerate(nus):
        ratio = (H[nu][2] / G[nu][2]).ravel()
        ax.scatter(np.repeat(waves, 1)[None, :].repeat(len(amps), 0).ravel() + 0.03 * (n - 1.5),
                   ratio, s=14, label="ν = %g Hz" % nu)
    ax.axhline(1, color="k", lw=0.8)
    ax.set_xlabel("number of waves k")
    ax.set_ylabel("head-frame / earth-frame speed")
    ax.set_title("the paper's metric |mean V_0| against the earth-frame one")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax = axes[2]
    for n, nu in enumerate(nus):
        ratio = (N[nu][2] / G[nu][2]).ravel()
        ax.scatter(np.array(waves)[None, :].repeat(len(amps), 0).ravel() + 0.03 * (n - 1.5),
                   ratio, s=14, label="ν = %g Hz" % nu)
    ax.set_xlabel("number of waves k")
    ax.set_ylabel("speed without / with the caudal term")
    ax.set_title("share of the caudal term (--no-caudal)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, figdir, "fig07c_speed_trends.png")


# ---- Figs. 8, 12, 13: midlines -------------------------------------------------------------

def midline_panel(ax, rows, title, cmap="plasma", head_dots=False, label_periods=False):
    snaps = sorted({int(r["snapshot"]) for r in rows})
    cm = plt.get_cmap(cmap)
    for n, s in enumerate(snaps):
        rr = [r for r in rows if int(r["snapshot"]) == s]
        x = [float(r["x"]) for r in rr]
        y = [float(r["y"]) for r in rr]
        c = cm(0.1 + 0.8 * n / max(1, len(snaps) - 1))
        ax.plot(x, y, "-", color=c, lw=1.4)
        ax.plot(x[:-1], y[:-1], "*", color=c, ms=5)  # segment origins ("LEDs")
        ax.plot(x[0], y[0], "o", color="r" if head_dots else c, ms=5 if head_dots else 4,
                zorder=5)
        if label_periods:
            n_t = float(rr[0]["t"]) * float(rr[0]["freq_hz"])
            n_t = round(n_t, 2)
            lab = "t = 0" if n_t == 0 else "t = T" if n_t == 1 else "t = %gT" % n_t
            ax.annotate(lab, (x[0], y[0]),
                        textcoords="offset points", xytext=(-6, 7), fontsize=8, ha="right")
    t0 = float([r for r in rows if int(r["snapshot"]) == snaps[0]][0]["t"])
    t1 = float([r for r in rows if int(r["snapshot"]) == snaps[-1]][0]["t"])
    ax.set_title("%s\n%d snapshots, t = %.2f..%.2f s" % (title, len(snaps), t0, t1), fontsize=9)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)


def midlines_forward(datadir, figdir):
    files = sorted(glob.glob(os.path.join(datadir, "midlines_forward_*.csv")))
    if not files:
        return
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for ax, f in zip(axes.ravel(), files):
        rows = read(f)
        midline_panel(ax, rows, gait_label(rows[0]))
    fig.suptitle("Fig. 8 analogue: midlines over the cycle 3T-4T, earth frame; the robot swims "
                 "head first towards -x\n(colour: time, dark = early; dot: nose O_0; stars: "
                 "segment origins O_j; the line ends at the tail tip)", fontsize=10)
    fig.tight_layout()
    save(fig, figdir, "fig08_midlines_forward.png")


def midlines_turning(datadir, figdir):
    files = sorted(glob.glob(os.path.join(datadir, "midlines_turning_*.csv")))
    if not files:
        return
    fig, axes = plt.subplots(1, len(files), figsize=(5 * len(files), 5), squeeze=False)
    for ax, f in zip(axes[0], files):
        rows = read(f)
        midline_panel(ax, rows, gait_label(rows[0], turn=True), head_dots=True)
    fig.suptitle("Fig. 12 analogue: turning, midlines over the cycle 3T-4T, earth frame "
                 "(colour: time, dark = early; red: nose)",
                 fontsize=10)
    fig.tight_layout()
    save(fig, figdir, "fig12_midlines_turning.png")


def transients(datadir, figdir):
    files = [os.path.join(datadir, "transient_%s.csv" % s) for s in ("straight", "turning")]
    files = [f for f in files if os.path.exists(f)]
    if not files:
        return
    fig, axes = plt.subplots(1, len(files), figsize=(6 * len(files), 5), squeeze=False)
    for ax, f in zip(axes[0], files):
        rows = read(f)
        midline_panel(ax, rows, "start from rest, %s: " % rows[0]["controller"].upper()
                      + gait_label(rows[0], turn=True), cmap="viridis", head_dots=True,
                      label_periods=True)
    fig.suptitle("Fig. 13 analogue: transients from rest with the CPG (23), one snapshot per "
                 "period, earth frame (colour: time, dark = t = 0; red: nose)", fontsize=10)
    fig.tight_layout()
    save(fig, figdir, "fig13_transient.png")


def settle_period(speeds, tol=0.02):
    """First period index from which every period's speed is within tol of the last one's."""
    ref = speeds[-1]
    k = len(speeds) - 1
    while k > 0 and abs(speeds[k - 1] / ref - 1) < tol:
        k -= 1
    return k


def transient_speeds(datadir, figdir, summary):
    f = os.path.join(datadir, "transient_speeds.csv")
    if not os.path.exists(f):
        return
    rows = read(f)
    runs = {}
    for r in rows:
        key = (r["controller"], float(r["freq_hz"]), float(r["amp_deg"]), float(r["waves"]))
        runs.setdefault(key, []).append((int(r["period"]), float(r["speed_mps"])))
    for key in runs:
        runs[key] = [s for _, s in sorted(runs[key])]
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6))
    ax = axes[0]
    show = [("law", 0.6, 25, 0.5), ("cpg", 0.6, 25, 0.5), ("law", 1.0, 25, 0.5),
            ("cpg", 1.0, 25, 0.5), ("law", 1.0, 25, 1.5), ("law", 1.0, 40, 1.5),
            ("law", 0.4, 25, 1.5)]
    for n, key in enumerate(show):
        if key not in runs:
            continue
        s = np.array(runs[key])
        ax.plot(np.arange(1, len(s) + 1), s / s[-1], "-o" if key[0] == "law" else "--s", ms=3,
                color="C%d" % n, label="%s: ν = %g Hz, A = %g°, k = %g" % key)
    ax.axhspan(0.98, 1.02, color="0.85", zorder=0)
    ax.axvline(3, color="k", lw=0.8, ls=":")
    ax.text(3.1, 0.12, "3T", fontsize=9)
    ax.set_xlabel("period n (speed over [(n-1)T, nT])")
    ax.set_ylabel("speed / speed of the 15th period")
    ax.set_title("per-period earth-frame speed from rest (grey: ±2%)")
    ax.set_ylim(0, 1.15)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    ax = axes[1]
    law = {k: v for k, v in runs.items() if k[0] == "law"}
    nus = sorted({k[1] for k in law})
    waves = sorted({k[3] for k in law})
    stats = [(key, settle_period(s)) for key, s in law.items()]
    for n, nu in enumerate(nus):
        med, lo, hi = [], [], []
        for w in waves:
            kk = [k for key, k in stats if key[1] == nu and key[3] == w]
            med.append(np.median(kk))
            lo.append(min(kk))
            hi.append(max(kk))
        x = np.array(waves) + 0.025 * (n - 1.5)
        med = np.array(med)
        ax.errorbar(x, med, yerr=[med - np.array(lo), np.array(hi) - med], fmt="-o", ms=4,
                    capsize=3, color="C%d" % n, label="ν = %g Hz" % nu)
    ax.axhline(3, color="k", lw=0.8, ls=":")
    ax.set_xticks(waves)
    ax.set_xlabel("number of waves k")
    ax.set_ylabel("transient length (periods)")
    ax.set_title("periods before the speed stays within 2% of the 15th period's\n"
                 "(law (21); median and range over the five amplitudes)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, figdir, "fig13b_transient_speeds.png")
    ks = np.array([k for _, k in stats])
    summary.append("transient length (periods to stay within 2%% of period 15, law): median %g, "
                   "min %d, max %d; <= 3 periods for %d of %d gaits"
                   % (np.median(ks), ks.min(), ks.max(), int((ks <= 3).sum()), len(ks)))
    for w in waves:
        kk = [k for key, k in stats if key[3] == w]
        summary.append("  k = %g: transient %d..%d periods" % (w, min(kk), max(kk)))
    for key in sorted(runs):
        if key[0] == "cpg":
            summary.append("  CPG nu = %g A = %g k = %g: transient %d periods (law: %d)"
                           % (key[1], key[2], key[3], settle_period(runs[key]),
                              settle_period(runs[("law",) + key[1:]])))


# ---- Fig. 9: lateral maxima ----------------------------------------------------------------

def lateral(datadir, figdir):
    files = sorted(glob.glob(os.path.join(datadir, "lateral_*.csv")))
    if not files:
        return
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for n, f in enumerate(files):
        rows = read(f)
        x = [float(r["arc_pct"]) for r in rows]
        y = [float(r["lat_max_pct"]) for r in rows]
        ax.plot(x, y, "-o", ms=4, color="C%d" % n, label=gait_label(rows[0]))
    ax.set_xlabel("position along the body, 100 x / L_r (%)")
    ax.set_ylabel("max lateral displacement, 100 |y| / L_r (%)")
    ax.set_title("Fig. 9 analogue: maximal lateral displacement over 3T-4T\n"
                 "from the mean swimming line (L_r = %.3f m; points: segment origins, tail tip)"
                 % L_R, fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_xlim(-2, 102)
    ax.set_ylim(bottom=0)
    fig.tight_layout()
    save(fig, figdir, "fig09_lateral.png")


# ---- Fig. 10: thrust over a cycle ----------------------------------------------------------

def thrust(datadir, figdir, summary):
    files = sorted(glob.glob(os.path.join(datadir, "thrust_*.csv")))
    if not files:
        return
    fig, axes = plt.subplots(2, 2, figsize=(12, 9.5))
    for ax, f in zip(axes.ravel(), files):
        rows = read(f)
        ph = np.array([float(r["phase"]) for r in rows])
        t = np.array([float(r["t"]) for r in rows])
        dt = np.median(np.diff(t))
        T = 1 / float(rows[0]["freq_hz"])
        means = []
        for col, name, mk, c in THRUST_NAMES:
            v = np.array([float(r[col]) for r in rows])
            mean = v.sum() * dt / T  # exact when every step is a row (--every 1)
            means.append(mean)
            step = max(1, len(ph) // 40)
            ax.plot(ph, v, "-" if mk != "--" else "--", color=c, lw=1.2)
            if mk != "--":
                ax.plot(ph[::step], v[::step], mk, color=c, ms=4, mfc="none")
            ax.plot([], [], ("-" + mk) if mk != "--" else "--", color=c, mfc="none",
                    label="%s: mean %+.4f N" % (name, mean))
        ax.axhline(0, color="k", lw=0.6)
        ax.set_title(gait_label(rows[0]) + "  (sum of means %+.4f N)" % sum(means), fontsize=9)
        ax.set_ylabel("thrust along u (N)")
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2,
                  frameon=False)
        ax.set_xlabel("phase in the cycle, t/T - 3", fontsize=8, labelpad=1)
        ax.grid(alpha=0.3)
        summary.append("thrust %s: reactive %+.5f caudal %+.5f lateral %+.5f axial %+.5f N"
                       % ((gait_label(rows[0]),) + tuple(means)))
    fig.suptitle("Fig. 10 analogue: thrust components over the cycle 3T-4T, projected on the "
                 "cycle's mean swimming direction u (> 0: thrust, < 0: drag)", fontsize=10)
    fig.tight_layout(h_pad=2.5)
    save(fig, figdir, "fig10_thrust.png")


# ---- Fig. 11: turning radius ---------------------------------------------------------------

def radius(rows, figdir, summary):
    fig, ax = plt.subplots(figsize=(7.5, 5))
    wf = sorted({(float(r["amp_deg"]), float(r["waves"])) for r in rows})
    for n, (a, k) in enumerate(wf):
        rr = sorted([r for r in rows if float(r["amp_deg"]) == a and float(r["waves"]) == k],
                    key=lambda r: float(r["turn"]))
        al = [float(r["turn"]) for r in rr]
        R = [num(r["radius_m"]) for r in rr]
        ax.plot(al, R, "-o", color="C%d" % n,
                label="waveform %d: A = %g°, k = %g (ν = %s Hz)" % (n + 1, a, k, rr[0]["freq_hz"]))
        summary.append("radius A = %g k = %g: " % (a, k)
                       + ", ".join("alpha %g -> %.3f m" % (x, y) for x, y in zip(al, R)))
    ax.set_xlabel("turning offset α")
    ax.set_ylabel("radius of the head path R_a (m)")
    ax.set_title("Fig. 11 analogue: turning radius (circle fit of the head path from 3T to 10 s)",
                 fontsize=10)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, figdir, "fig11_radius.png")


# ---- summary numbers -----------------------------------------------------------------------

def optimum(datadir, figdir, rows, summary):
    """The optimiser's gaits on the speed map (lighthill optimize, docs/optimize.md)."""
    import json
    p = lambda n: os.path.join(datadir, n)  # noqa: E731
    if not (os.path.exists(p("optimize_box.json")) and os.path.exists(p("optimize.csv"))):
        return
    box = json.load(open(p("optimize_box.json")))["best"]
    full = json.load(open(p("optimize.json")))["best"]
    evals = read(p("optimize.csv"))
    G = grid(rows)
    nu = max(G)  # the optimum within the sweep's box lies on its highest frequency
    amps, waves, Z, lim = G[nu]
    feas = [r for r in rows if r["status"] == "ok" and r["torque_limited"] == "0"]
    cell = max(feas, key=lambda r: num(r["speed_mps"]))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12.5, 5.0))
    im = a1.imshow(Z, origin="lower", cmap="viridis", aspect="auto", vmin=0,
                   extent=(-0.5, len(waves) - 0.5, -0.5, len(amps) - 0.5))
    for i in range(len(amps)):
        for j in range(len(waves)):
            if not np.isnan(Z[i, j]):
                a1.text(j, i + 0.2, "%.3f" % Z[i, j], ha="center", fontsize=7,
                        color="k" if Z[i, j] > 0.6 * np.nanmax(Z) else "w")
            if lim[i, j]:
                limit_cross(a1, i, j, 1.4)
    if float(cell["freq_hz"]) == nu:
        a1.add_patch(plt.Rectangle((waves.index(float(cell["waves"])) - 0.5,
                                    amps.index(float(cell["amp_deg"])) - 0.5), 1, 1,
                                   fill=False, ec="r", lw=2))
    if abs(box["freq_hz"] - nu) < 1e-9:
        x = np.interp(box["waves"], waves, range(len(waves)))
        y = np.interp(box["amp_deg"], amps, range(len(amps)))
        a1.plot([x], [y], marker="*", ms=18, mfc="orange", mec="k")
    grid_axes(a1, amps, waves)
    a1.set_title("speed map at ν = %g Hz: red box, fastest cell within 0.57 N m (%.3f m/s);\n"
                 "star, the optimum in the sweep's box (k = %.3f, A = %.2f°: %.3f m/s)"
                 % (nu, num(cell["speed_mps"]), box["waves"], box["amp_deg"], box["speed_mps"]),
                 fontsize=9)
    fig.colorbar(im, ax=a1).set_label("cruising speed (m/s)")
    ok = [r for r in evals if r["status"] == "ok"]
    sc = a2.scatter([num(r["max_motor_torque_nm"]) for r in ok], [num(r["speed_mps"]) for r in ok],
                    c=[num(r["freq_hz"]) for r in ok], cmap="plasma", s=14,
                    marker="o", label="optimiser's evaluations")
    fig.colorbar(sc, ax=a2).set_label("frequency ν (Hz)")
    ss = [r for r in rows if r["status"] == "ok"]
    a2.scatter([num(r["max_motor_torque_nm"]) for r in ss], [num(r["speed_mps"]) for r in ss],
               marker="s", s=16, facecolors="none", edgecolors="0.5", label="the 100-gait sweep")
    a2.plot([full["max_motor_torque_nm"]], [full["speed_mps"]], marker="*", ms=18, mfc="orange",
            mec="k", ls="none", label="optimum, default bounds: %.3f m/s" % full["speed_mps"])
    a2.axvline(0.57, color="r", ls="--", lw=1, label="servo limit 0.57 N m")
    a2.set_xlabel("peak motor torque over the last period (N m)")
    a2.set_ylabel("cruising speed (m/s)")
    a2.set_xlim(0, 1.5)
    a2.legend(fontsize=8, loc="lower right")
    a2.set_title("every evaluation of lighthill optimize (ν 0.4-1.2 Hz, A 10-50°, k 0.25-2)",
                 fontsize=9)
    fig.tight_layout()
    save(fig, figdir, "fig14_optimum.png")
    summary.append("optimum within the sweep's box: %.4f m/s (sweep's best cell within the limit "
                   "%.4f m/s); default bounds: %.4f m/s at nu = %.3f Hz, A = %.2f deg, k = %.3f"
                   % (box["speed_mps"], num(cell["speed_mps"]), full["speed_mps"],
                      full["freq_hz"], full["amp_deg"], full["waves"]))


def sweep_summary(name, rows, summary):
    ok = [r for r in rows if r["status"] == "ok"]
    sp = [num(r["speed_mps"]) for r in ok]
    summary.append("%s: %d gaits ok of %d; speed %.3f..%.3f m/s" % (name, len(ok), len(rows),
                                                                    min(sp), max(sp)))
    for nu in sorted({r["freq_hz"] for r in ok}, key=float):
        rr = [r for r in ok if r["freq_hz"] == nu]
        b = max(rr, key=lambda r: num(r["speed_mps"]))
        w = min(rr, key=lambda r: num(r["speed_mps"]))
        nlim = sum(r["torque_limited"] == "1" for r in rr)
        summary.append("  nu = %s: fastest A = %s k = %s (%.3f m/s), slowest A = %s k = %s "
                       "(%.3f m/s), %d torque-limited" % (nu, b["amp_deg"], b["waves"],
                                                          num(b["speed_mps"]), w["amp_deg"],
                                                          w["waves"], num(w["speed_mps"]), nlim))


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    datadir = sys.argv[1]
    figdir = sys.argv[2] if len(sys.argv) == 3 else datadir
    os.makedirs(figdir, exist_ok=True)
    summary = []
    p = lambda n: os.path.join(datadir, n)  # noqa: E731
    if os.path.exists(p("sweep_forward.csv")):
        rows = read(p("sweep_forward.csv"))
        sweep_summary("forward, earth-frame speed", rows, summary)
        G = speed_maps(rows, figdir, "fig07_speed_maps.png",
                       "Fig. 7 analogue: simulated cruising speed, earth-frame head displacement "
                       "over the last full period / T")
        vmax = float(np.nanmax(np.concatenate([g[2].ravel() for g in G.values()])))
        if os.path.exists(p("sweep_forward_head.csv")):
            rh = read(p("sweep_forward_head.csv"))
            sweep_summary("forward, head-frame speed", rh, summary)
            speed_maps(rh, figdir, "fig07b_speed_maps_head.png",
                       "Fig. 7 analogue, the paper's printed metric: |period mean of V_0| in the "
                       "head frame", vmax=vmax)
            if os.path.exists(p("sweep_forward_nocaudal.csv")):
                rn = read(p("sweep_forward_nocaudal.csv"))
                sweep_summary("forward, no caudal term", rn, summary)
                speed_trends(rows, rh, rn, figdir)
                ratio = [num(a["speed_mps"]) / num(b["speed_mps"]) for a, b in zip(rows, rn)]
                summary.append("speed with / without the caudal term: %.2f..%.2f (median %.2f)"
                               % (min(ratio), max(ratio), float(np.median(ratio))))
            ratio = [num(b["speed_mps"]) / num(a["speed_mps"]) for a, b in zip(rows, rh)]
            summary.append("head-frame / earth-frame speed: %.3f..%.3f" % (min(ratio), max(ratio)))
        if os.path.exists(p("sweep_forward_saturated.csv")):
            rs = read(p("sweep_forward_saturated.csv"))
            sweep_summary("forward, servo saturation", rs, summary)
            saturated_maps(rows, rs, figdir, summary, vmax)
        optimum(datadir, figdir, rows, summary)
    if os.path.exists(p("sweep_turning.csv")):
        radius(read(p("sweep_turning.csv")), figdir, summary)
    midlines_forward(datadir, figdir)
    lateral(datadir, figdir)
    thrust(datadir, figdir, summary)
    midlines_turning(datadir, figdir)
    transients(datadir, figdir)
    transient_speeds(datadir, figdir, summary)
    with open(os.path.join(figdir, "summary.txt"), "w") as f:
        f.write("\n".join(summary) + "\n")
    print("\n".join(summary))


if __name__ == "__main__":
    main()
