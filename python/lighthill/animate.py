# SPDX-License-Identifier: MIT
"""Render a recording of the robot swimming into an MP4 (matplotlib + ffmpeg) or a GIF
(matplotlib + Pillow): the body seen from above, drawn to scale, with the head's trail, the time,
the speed of the last completed period and, optionally, the four thrust components as arrows.

    import lighthill as lh
    from lighthill import animate
    rec = lh.record(lh.Model.amphibot3(), duration=4, fps=25)
    animate.render(rec, "swim.gif", size=(480, 270))

    python3 -m lighthill.animate RECORDING.json --out swim.mp4 [--fps 25] [--size 640x360]
                                 [--thrust] [--progress]

A recording is what lighthill.record returns, or the JSON that `lighthill animate` writes on
this module's stdin, `lighthill view` embeds in its page and `lighthill view --recording
FILE.json` writes (docs/file-formats.md, Recordings); save(rec, "FILE.json") writes one, load
reads it back;
`lighthill animate --out swim.gif ...` simulates and runs this module. See docs/python.md.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

THRUST_LABELS = ("reactive body", "caudal", "lateral drag", "axial drag")
THRUST_COLORS = ("#d62728", "#2ca02c", "#9467bd", "#ff7f0e")


class RenderError(Exception):
    """A renderer failure that is not the caller's input: a missing dependency, a writer error."""


def from_json(obj, run=0):
    """A recording from its JSON text or parsed dict (docs/file-formats.md, Recordings): a dict
    with numpy arrays t (n,), x and y (n, vertices) in m, thrust (n, 4, 2) in N, the list
    periods (k, t_end, speed) and the scalars of the JSON (model, body_length, gait, ...). A page
    of several gaits (`lighthill view --also`) holds them in "runs": run picks one."""
    d = json.loads(obj) if isinstance(obj, (str, bytes)) else dict(obj)
    if d.get("format") != "lighthill recording":
        raise ValueError("not a lighthill recording (its \"format\" is %r)" % d.get("format"))
    if "runs" in d:
        if not isinstance(run, int) or not 0 <= run < len(d["runs"]):
            raise ValueError("run %r: the recording has %d gaits" % (run, len(d["runs"])))
        d = dict(d["runs"][run])
    rec = dict(d)
    rec["t"] = np.asarray(d["t"], dtype=float)
    n = rec["t"].shape[0]
    rec["x"] = np.asarray(d["x"], dtype=float).reshape(n, -1)
    rec["y"] = np.asarray(d["y"], dtype=float).reshape(n, -1)
    if d.get("z") is not None:  # a 3-D model: the heights (the side view)
        rec["z"] = np.asarray(d["z"], dtype=float).reshape(n, -1)
        if rec["z"].shape != rec["x"].shape:
            raise ValueError("the recording's z does not match its x")
    th = d.get("thrust")
    rec["thrust"] = (np.asarray(th, dtype=float).reshape(n, 4, 2) if th is not None
                     else np.full((n, 4, 2), np.nan))
    if n < 1 or rec["x"].shape != rec["y"].shape or rec["x"].shape[1] < 2:
        raise ValueError("a recording needs at least one frame of at least 2 midline vertices")
    rec["periods"] = list(d.get("periods", []))
    _check_finite(rec)
    return rec


def _check_finite(rec):
    """Times and midline coordinates must be finite numbers (a NaN, null or 1e999 among them
    is refused, naming the field and its index; the thrust may be null: not drawn)."""
    for k in ("t", "x", "y", "z"):
        a = rec.get(k)
        if a is None:
            continue
        a = np.asarray(a, dtype=float)
        bad = np.argwhere(~np.isfinite(a))
        if bad.size:
            i = tuple(int(v) for v in bad[0])
            raise ValueError("the recording's %s[%s] is %r: times and coordinates must be finite "
                             "numbers" % (k, ", ".join(map(str, i)), float(a[i])))


def load(path):
    """A recording from a JSON file ("-": stdin)."""
    if path == "-":
        return from_json(sys.stdin.read())
    with open(path, "r", encoding="utf-8") as f:
        return from_json(f.read())


# the keys of a recording's JSON object, in the order `lighthill view --recording` writes them
# (docs/file-formats.md, Recordings); z only for a 3-D model
_KEYS = ("format", "version", "model", "body_length", "gait", "dt", "duration", "t_end",
         "interval", "fps", "speed", "status", "frames", "vertices", "t", "x", "y", "z", "thrust",
         "periods")


def _plain(v):
    """v as JSON values: numpy arrays and numbers as lists and floats, non-finite numbers None."""
    if isinstance(v, np.ndarray):
        return _plain(v.tolist())
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


def _one(rec):
    d = from_json(rec) if isinstance(rec, (str, bytes)) else rec
    if not isinstance(d, dict) or d.get("format") != "lighthill recording" or "t" not in d:
        raise ValueError("not a lighthill recording (lighthill.record's result or from_json's)")
    n = len(d["t"])
    out = {}
    for k in _KEYS:
        if k not in d or (k == "z" and d[k] is None):
            continue
        v = d[k]
        if k == "thrust":  # n rows of 8: (x, y) of the four components
            v = np.asarray(v, dtype=float).reshape(n, 8)
        elif k == "frames":
            v = n
        out[k] = _plain(v)
    return out


def to_json(rec):
    """The JSON text of a recording (lighthill.record's result, from_json's dict, or a list of
    them: the several-gait form {"format", "version", "runs"}), written by the library's one
    writer of recordings (lh_recording_json), laid out as `lighthill view --recording` writes
    it: one top-level key a line, numbers as the shortest text that reads back the same (a
    recording from lighthill.record keeps its full precision; the CLI's has 6 digits, which read
    back and written again give the CLI's text), NaN as null, '<' as \\u003c; status from the
    speed ("ok" when finite, else "short"). from_json reads it back."""
    from . import _files  # (the package's library, loaded on first use)
    runs = [_one(r) for r in rec] if isinstance(rec, (list, tuple)) else [_one(rec)]
    return _files.recording_json(runs)


def save(rec, path):
    """Write a recording (as to_json) to the file path ("-": stdout): what `lighthill view
    --recording FILE.json` writes, and what load and `python3 -m lighthill.animate` read."""
    text = to_json(rec)
    if path == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def _inches(px, dpi):
    """Figure inches that matplotlib turns back into exactly px pixels (int(inches * dpi))."""
    w = px / dpi
    while int(w * dpi) < px:
        w = math.nextafter(w, math.inf)
    return w


def _gif_writer_class():
    try:
        from PIL import Image
    except ImportError as e:
        raise RenderError("a GIF needs Pillow (Debian: apt-get install python3-pil): %s" % e)
    from io import BytesIO

    from matplotlib.animation import PillowWriter

    class GifWriter(PillowWriter):
        """matplotlib's Pillow writer, with the format named (the output file may be a temporary
        name without the .gif suffix) and the frames kept as palette images."""

        def setup(self, fig, outfile, dpi=None):
            super().setup(fig, outfile, dpi=dpi)
            self._lh_frames = []

        def grab_frame(self, **savefig_kwargs):
            buf = BytesIO()
            self.fig.savefig(buf, **{**savefig_kwargs, "format": "rgba", "dpi": self.dpi})
            im = Image.frombuffer("RGBA", self.frame_size, buf.getbuffer(), "raw", "RGBA", 0,
                                  1).convert("RGB")
            # each frame its own palette of 64 colours (few colours are drawn: no dithering)
            self._lh_frames.append(im.quantize(colors=64))

        def finish(self):
            self._lh_frames[0].save(self.outfile, format="GIF", save_all=True,
                                    append_images=self._lh_frames[1:],
                                    duration=int(round(1000 / self.fps)), loop=0)

    return GifWriter


def _smooth(v, n):
    """Centred moving average over n samples (the camera: no jitter at the tail-beat)."""
    if n <= 1 or v.shape[0] < 2:
        return v
    k = np.ones(n) / n
    pad = np.concatenate([np.full(n // 2, v[0]), v, np.full(n - 1 - n // 2, v[-1])])
    return np.convolve(pad, k, mode="valid")[:v.shape[0]]


def render(rec, out, fmt=None, fps=None, size=(640, 360), thrust=False, progress=None):
    """Render rec (lighthill.record or from_json) into out, format fmt ("mp4" or "gif"; None:
    out's suffix), fps frames per second (None: the recording's, else 25), size (width, height)
    in pixels, with the thrust arrows if thrust. progress: a function(k, n) called after each
    frame, or None. Raises ValueError for bad arguments, RenderError when a dependency is
    missing or the writer fails."""
    if isinstance(rec, (str, bytes)):
        rec = from_json(rec)
    _check_finite(rec)
    if fmt is None:
        fmt = os.path.splitext(str(out))[1].lower().lstrip(".")
    if fmt not in ("mp4", "gif"):
        raise ValueError("format %r: must be mp4 or gif" % (fmt,))
    fps = float(fps if fps is not None else rec.get("fps") or 25)
    if not (math.isfinite(fps) and 0 < fps <= 240):
        raise ValueError("fps %r: must be in (0, 240]" % fps)
    w, h = (int(size[0]), int(size[1]))
    if not (16 <= w <= 4096 and 16 <= h <= 4096):
        raise ValueError("size %dx%d: each side must be 16 to 4096 pixels" % (w, h))
    if fmt == "mp4" and (w % 2 or h % 2):
        raise ValueError("size %dx%d: an MP4 (H.264, yuv420p) needs even sides" % (w, h))
    try:
        import matplotlib
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib import animation
    except ImportError as e:
        raise RenderError("animations need matplotlib (Debian: apt-get install "
                          "python3-matplotlib): %s" % e)
    if fmt == "mp4":
        if not animation.FFMpegWriter.isAvailable():
            raise RenderError("an MP4 needs ffmpeg on PATH (Debian: apt-get install ffmpeg; "
                              "matplotlib looks for %r)" % matplotlib.rcParams["animation.ffmpeg_path"])
        writer = animation.FFMpegWriter(fps=fps, codec="libx264",
                                        extra_args=["-pix_fmt", "yuv420p", "-f", "mp4"])
    else:
        writer = _gif_writer_class()(fps=fps)

    t, x, y, th = rec["t"], rec["x"], rec["y"], rec["thrust"]
    n = t.shape[0]
    L = float(rec.get("body_length") or (np.hypot(np.diff(x[0]), np.diff(y[0])).sum()))
    periods = rec["periods"]
    p_end = np.array([p["t_end"] for p in periods], dtype=float)
    p_speed = np.array([p["speed"] if p["speed"] is not None else np.nan for p in periods],
                       dtype=float)

    dpi = 100.0
    fig = Figure(figsize=(_inches(w, dpi), _inches(h, dpi)), dpi=dpi)
    FigureCanvasAgg(fig)
    z = rec.get("z")
    # a 3-D model: the top view above, the side view (x, z) below, on one horizontal scale
    side_frac = 0.38 if z is not None else 0.0
    ax = fig.add_axes([0.0, side_frac, 1.0, 1.0 - side_frac])
    axes = [ax]
    if z is not None:
        axs = fig.add_axes([0.0, 0.0, 1.0, side_frac - 0.01])
        axes.append(axs)
    for a in axes:
        a.set_facecolor("#eef5fb")
        a.set_xticks([])
        a.set_yticks([])
        for s in a.spines.values():
            s.set_visible(False)
    # the camera: a window of 3.2 body lengths across, on the body's centre averaged over a
    # period (the view keeps the figure's aspect: equal scales in x and y)
    cx, cy = np.nanmean(x, axis=1), np.nanmean(y, axis=1)
    freq = (rec.get("gait") or {}).get("freq_hz") or 1.0
    dtf = float(np.median(np.diff(t))) if n > 1 else 1.0
    nav = max(1, int(round(1.0 / (freq * dtf)))) if dtf > 0 else 1
    cx, cy = _smooth(cx, nav), _smooth(cy, nav)
    half_w = 1.6 * L
    half_h = half_w * h * (1.0 - side_frac) / w
    # a grid every 0.1 m drawn over the whole swim (it shows the motion under the camera)
    x0, x1 = np.nanmin(x) - 2 * half_w, np.nanmax(x) + 2 * half_w
    y0, y1 = np.nanmin(y) - 2 * half_h, np.nanmax(y) + 2 * half_h
    grid = 0.1 if L < 5 else 10 ** math.floor(math.log10(L))
    for gx in np.arange(math.floor(x0 / grid) * grid, x1, grid):
        ax.axvline(gx, color="#d3e0ec", lw=0.8, zorder=0)
    for gy in np.arange(math.floor(y0 / grid) * grid, y1, grid):
        ax.axhline(gy, color="#d3e0ec", lw=0.8, zorder=0)
    px_per_m = w / (2 * half_w)
    trail, = ax.plot([], [], color="#6aa0d8", lw=1.5, zorder=1)
    body, = ax.plot([], [], color="#1b3a5c", lw=max(2.0, 0.06 * L * px_per_m * 72 / dpi),
                    solid_capstyle="round", solid_joinstyle="round", zorder=3)
    head, = ax.plot([], [], "o", color="#e8590c", ms=max(3.0, 0.07 * L * px_per_m * 72 / dpi),
                    zorder=4)
    fs = max(6.0, min(12.0, h / 30.0))
    g = rec.get("gait") or {}
    title = "%s   nu %g Hz, A %.4g deg, k %g%s" % (
        rec.get("model", ""), g.get("freq_hz", float("nan")), g.get("amp_deg", float("nan")),
        g.get("waves", float("nan")), (", alpha %g" % g["turn"]) if g.get("turn") else "")
    ax.text(0.015, 0.97, title, transform=ax.transAxes, va="top", fontsize=fs, zorder=5)
    clock = ax.annotate("", xy=(0.015, 0.97), xycoords="axes fraction", xytext=(0, -1.6 * fs),
                        textcoords="offset points", va="top", fontsize=fs, family="monospace",
                        zorder=5)
    # the scale bar: the longest of 1, 2, 5, 10 grid steps within a quarter of the width
    bar = max([grid * f for f in (1, 2, 5, 10) if grid * f * px_per_m <= 0.25 * w] or [grid])
    scale_line, = ax.plot([], [], color="#333333", lw=2, zorder=5)
    scale_text = ax.text(0, 0, "%g cm" % round(bar * 100, 6) if bar < 1 else "%g m" % bar, fontsize=fs,
                         zorder=5)
    arrows = []
    if thrust:
        # half a body length for the 75th percentile of the magnitudes (the start's transient
        # and the reactive force's peaks would shrink the rest to nothing)
        mag = np.hypot(th[..., 0], th[..., 1])
        mag = mag[np.isfinite(mag)]
        fmax = float(np.percentile(mag, 75)) if mag.size else 0.0
        k_arrow = 0.5 * L / fmax if fmax > 0 else 0.0
        for c in range(4):
            a = ax.annotate("", xy=(0, 0), xytext=(0, 0), zorder=6,
                            arrowprops=dict(arrowstyle="-|>", color=THRUST_COLORS[c], lw=2.2))
            arrows.append(a)
        for c in range(4):
            ax.plot([], [], color=THRUST_COLORS[c], lw=2, label=THRUST_LABELS[c])
        ax.legend(loc="lower right", fontsize=fs * 0.85, framealpha=0.8,
                  title="thrust (%.3g N = %.2g body length)" % (fmax, 0.5), title_fontsize=fs * 0.85)

    if z is not None:
        cz = _smooth(np.nanmean(z, axis=1), nav)
        half_z = half_w * h * (side_frac - 0.01) / w
        z0, z1 = np.nanmin(z) - 2 * half_z, np.nanmax(z) + 2 * half_z
        for gx in np.arange(math.floor(x0 / grid) * grid, x1, grid):
            axs.axvline(gx, color="#d3e0ec", lw=0.8, zorder=0)
        for gz in np.arange(math.floor(z0 / grid) * grid, z1, grid):
            axs.axhline(gz, color="#d3e0ec", lw=0.8, zorder=0)
        axs.axhline(0.0, color="#9bbbd6", lw=1.2, ls="--", zorder=0)  # the starting depth
        trail_s, = axs.plot([], [], color="#6aa0d8", lw=1.5, zorder=1)
        body_s, = axs.plot([], [], color="#1b3a5c", lw=max(2.0, 0.06 * L * px_per_m * 72 / dpi),
                           solid_capstyle="round", solid_joinstyle="round", zorder=3)
        head_s, = axs.plot([], [], "o", color="#e8590c",
                           ms=max(3.0, 0.07 * L * px_per_m * 72 / dpi), zorder=4)
        axs.text(0.015, 0.93, "side view (x, z), z up", transform=axs.transAxes, va="top",
                 fontsize=fs, zorder=5)
        depth = axs.text(0.985, 0.93, "", transform=axs.transAxes, va="top", ha="right",
                         fontsize=fs, family="monospace", zorder=5)
        ax.text(0.985, 0.97, "top view (x, y)", transform=ax.transAxes, va="top", ha="right",
                fontsize=fs, zorder=5)

    def draw(k):
        xl = (cx[k] - half_w, cx[k] + half_w)
        yl = (cy[k] - half_h, cy[k] + half_h)
        ax.set_xlim(*xl)
        ax.set_ylim(*yl)
        if z is not None:
            axs.set_xlim(*xl)
            axs.set_ylim(cz[k] - half_z, cz[k] + half_z)
            trail_s.set_data(x[:k + 1, 0], z[:k + 1, 0])
            body_s.set_data(x[k], z[k])
            head_s.set_data([x[k, 0]], [z[k, 0]])
            depth.set_text("head z = %+.3f m" % z[k, 0])
        trail.set_data(x[:k + 1, 0], y[:k + 1, 0])
        body.set_data(x[k], y[k])
        head.set_data([x[k, 0]], [y[k, 0]])
        j = np.searchsorted(p_end, t[k] + 1e-9, side="right") - 1
        v = ("%.3f m/s (period %d)" % (p_speed[j], periods[j]["k"] + 1) if j >= 0
             else "- (no period yet)")
        clock.set_text("t = %6.2f s   speed %s" % (t[k], v))
        sx, sy = xl[0] + 0.03 * (xl[1] - xl[0]), yl[0] + 0.05 * (yl[1] - yl[0])
        scale_line.set_data([sx, sx + bar], [sy, sy])
        scale_text.set_position((sx, sy + 0.015 * (yl[1] - yl[0])))
        if arrows:
            for c, a in enumerate(arrows):
                f = th[k, c]
                ok = np.all(np.isfinite(f))
                a.xy = (cx[k] + k_arrow * f[0], cy[k] + k_arrow * f[1]) if ok else (cx[k], cy[k])
                a.set_position((cx[k], cy[k]))

    try:
        with writer.saving(fig, str(out), dpi):
            for k in range(n):
                draw(k)
                writer.grab_frame()
                if progress:
                    progress(k + 1, n)
    except Exception as e:  # the writers raise broadly (OSError, RuntimeError, CalledProcessError)
        raise RenderError("writing %s: %s" % (out, e)) from e


def _size(s):
    p = s.lower().split("x")
    if len(p) != 2 or not all(q.isdigit() for q in p):
        raise argparse.ArgumentTypeError("%r is not WIDTHxHEIGHT in pixels (e.g. 640x360)" % s)
    return int(p[0]), int(p[1])


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="python3 -m lighthill.animate",
        description="Render a lighthill recording (JSON; '-': stdin) into an MP4 or a GIF.")
    ap.add_argument("recording", nargs="?", default="-", help="recording JSON file, - = stdin")
    ap.add_argument("--out", required=True, help="FILE.mp4 or FILE.gif")
    ap.add_argument("--format", choices=("mp4", "gif"), help="default: --out's suffix")
    ap.add_argument("--fps", type=float, help="frames per second (default: the recording's)")
    ap.add_argument("--size", type=_size, default=(640, 360), help="WxH pixels (640x360)")
    ap.add_argument("--thrust", action="store_true", help="draw the thrust components")
    ap.add_argument("--progress", action="store_true", help="frame count on stderr")
    a = ap.parse_args(argv)
    prog = "lighthill animate"
    try:
        rec = load(a.recording)
    except (OSError, ValueError, KeyError, TypeError) as e:
        print("%s: reading the recording %s: %s" % (prog, a.recording, e), file=sys.stderr)
        return 2

    def show(k, n):
        if k == n or k % 5 == 0:
            sys.stderr.write("\r  frame %d / %d" % (k, n))
            if k == n:
                sys.stderr.write("\r%40s\r" % "")
            sys.stderr.flush()

    try:
        render(rec, a.out, fmt=a.format, fps=a.fps, size=a.size, thrust=a.thrust,
               progress=show if a.progress else None)
    except ValueError as e:
        print("%s: %s" % (prog, e), file=sys.stderr)
        return 2
    except RenderError as e:
        print("%s: %s" % (prog, e), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
