# SPDX-License-Identifier: MIT
"""Model and Gait, and the checks of a run's options against a model (the library's rules:
lh_run_check_opts, lh_gait_validate)."""
import ctypes
import json
import math
import numbers
import os
from ctypes import byref, c_int, c_void_p

import numpy as np

from . import _lib as L
from ._errors import GaitError, ModelError, OptionError
from ._common import (_check, _cstr, _errbuf, _finite, _integer, _ptr, _raise, _real, _status_text,
                      _text)


# ---- gait -----------------------------------------------------------------------------------------
class _Conflict(ValueError, TypeError):
    """Two names of one field given together: a ValueError (also a TypeError, what 1.x raised)."""


class Gait:
    """A gait: the travelling-wave law (21) or the CPG (23).

    freq: nu, Hz (> 0); amp_deg: A, degrees (converted as the CLI does, amp = amp_deg pi / 180);
    waves: k, waves along the body; turn: alpha, turning offset (fraction of A); cpg: the CPG
    network generates the set points instead of the law; ramp: smooth start, s (0: off);
    cpg_w: coupling weight, 1/s; cpg_a: amplitude convergence rate, 1/s. amp: A in radians
    instead of amp_deg (give one of the two: both is a ValueError naming both, also a TypeError
    as in 1.x; neither: 25 deg; the only pair of names of one field a Gait takes). 3-D models
    (docs/3d.md): the pitch wave of the pitch motors, pitch_amp_deg, pitch_waves,
    pitch_offset_deg, pitch_phase_deg, and the roll wave, roll_* likewise (degrees; 0 by
    default; a run refuses a non-zero one the model has no motor for, lh_gait_model_check).
    The CPG for every motor (docs/3d.md): cpg_pitch_amp_deg, cpg_pitch_lag_deg,
    cpg_pitch_offset_deg and cpg_roll_* likewise (degrees; None: not given); any of them given
    gives each axis its own CPG chain (cpg_axes, lhGait.cpg_axes; the others 0), as the CLI's
    --cpg-pitch-amp etc.; they drive the motors under the CPG (cpg=True).
    Checked by lh_gait_check (GaitError); a Gait never changes once built: g.replace(turn=0.2)
    gives another one.
    """

    __slots__ = ("_g", "_amp_deg")
    _FIELDS = ("freq", "amp_deg", "waves", "turn", "cpg", "ramp", "cpg_w", "cpg_a")
    _FIELDS3 = ("pitch_amp_deg", "pitch_waves", "pitch_offset_deg", "pitch_phase_deg",
                "roll_amp_deg", "roll_waves", "roll_offset_deg", "roll_phase_deg")
    _FIELDS_CPG = ("cpg_pitch_amp_deg", "cpg_pitch_lag_deg", "cpg_pitch_offset_deg",
                   "cpg_roll_amp_deg", "cpg_roll_lag_deg", "cpg_roll_offset_deg")

    def __init__(self, freq=1.0, amp_deg=None, waves=0.5, turn=0.0, cpg=False, ramp=0.0,
                 cpg_w=10.0, cpg_a=20.0, *, amp=None, pitch_amp_deg=0.0, pitch_waves=0.0,
                 pitch_offset_deg=0.0, pitch_phase_deg=0.0, roll_amp_deg=0.0, roll_waves=0.0,
                 roll_offset_deg=0.0, roll_phase_deg=0.0, cpg_pitch_amp_deg=None,
                 cpg_pitch_lag_deg=None, cpg_pitch_offset_deg=None, cpg_roll_amp_deg=None,
                 cpg_roll_lag_deg=None, cpg_roll_offset_deg=None):
        g = L.lhGait()
        g.freq = _real("freq", freq)
        if amp is not None and amp_deg is not None:
            raise _Conflict("Gait: amp (rad) and amp_deg (deg) are both given: they are one "
                            "field, A; give one of the two")
        if amp is None:
            self._amp_deg = _real("amp_deg", 25.0 if amp_deg is None else amp_deg)
            g.amp = self._amp_deg * math.pi / 180.0  # as the CLI: s->amp_deg * M_PI / 180.0
        else:
            g.amp = _real("amp", amp)
            self._amp_deg = None
        g.waves = _real("waves", waves)
        g.turn = _real("turn", turn)
        g.ramp = _real("ramp", ramp)
        if not isinstance(cpg, (bool, np.bool_, numbers.Integral)) or int(cpg) not in (0, 1):
            raise TypeError("cpg: expected True or False, got %r" % (cpg,))
        g.cpg = int(bool(cpg))
        g.cpg_w = _real("cpg_w", cpg_w)
        g.cpg_a = _real("cpg_a", cpg_a)
        for law, vals in (("pitch", (pitch_amp_deg, pitch_waves, pitch_offset_deg,
                                     pitch_phase_deg)),
                          ("roll", (roll_amp_deg, roll_waves, roll_offset_deg, roll_phase_deg))):
            for name, v in zip(("amp", "waves", "offset", "phase"), vals):
                key = "%s_%s" % (law, name) + ("" if name == "waves" else "_deg")
                x = _real(key, v)
                setattr(g, "%s_%s" % (law, name), x if name == "waves" else x * math.pi / 180.0)
        cv = (cpg_pitch_amp_deg, cpg_pitch_lag_deg, cpg_pitch_offset_deg, cpg_roll_amp_deg,
              cpg_roll_lag_deg, cpg_roll_offset_deg)
        for key, v in zip(self._FIELDS_CPG, cv):
            if v is not None:
                setattr(g, key[:-4], _real(key, v) * math.pi / 180.0)
                g.cpg_axes = 1
        _check_gait(g)
        self._g = g

    @classmethod
    def _from_c(cls, c):
        self = cls.__new__(cls)
        self._g = L.lhGait.from_buffer_copy(c)
        self._amp_deg = None
        return self

    def _c(self):
        return L.lhGait.from_buffer_copy(self._g)

    freq = property(lambda s: s._g.freq, doc="nu, Hz")
    amp = property(lambda s: s._g.amp, doc="A, rad")
    amp_deg = property(lambda s: s._amp_deg if s._amp_deg is not None
                       else s._g.amp * 180.0 / math.pi, doc="A, degrees")
    waves = property(lambda s: s._g.waves, doc="k, waves along the body")
    turn = property(lambda s: s._g.turn, doc="alpha, turning offset, fraction of A")
    ramp = property(lambda s: s._g.ramp, doc="smooth start, s (0: off)")
    cpg = property(lambda s: bool(s._g.cpg), doc="the CPG (23) generates the set points")
    cpg_w = property(lambda s: s._g.cpg_w, doc="CPG coupling weight, 1/s")
    cpg_a = property(lambda s: s._g.cpg_a, doc="CPG amplitude convergence rate, 1/s")
    period = property(lambda s: 1.0 / s._g.freq, doc="T = 1/nu, s")
    pitch_amp_deg = property(lambda s: s._g.pitch_amp * 180.0 / math.pi, doc="A_p, degrees")
    pitch_waves = property(lambda s: s._g.pitch_waves, doc="k_p, pitch waves")
    pitch_offset_deg = property(lambda s: s._g.pitch_offset * 180.0 / math.pi,
                                doc="constant pitch set point, degrees")
    pitch_phase_deg = property(lambda s: s._g.pitch_phase * 180.0 / math.pi,
                               doc="phase of the pitch wave, degrees")
    roll_amp_deg = property(lambda s: s._g.roll_amp * 180.0 / math.pi, doc="roll amplitude, deg")
    roll_waves = property(lambda s: s._g.roll_waves, doc="roll waves")
    roll_offset_deg = property(lambda s: s._g.roll_offset * 180.0 / math.pi,
                               doc="constant roll set point, degrees")
    roll_phase_deg = property(lambda s: s._g.roll_phase * 180.0 / math.pi,
                              doc="phase of the roll wave, degrees")

    cpg_axes = property(lambda s: bool(s._g.cpg_axes),
                        doc="each axis its own CPG chain (a cpg_pitch_*/cpg_roll_* given)")
    cpg_pitch_amp_deg = property(lambda s: s._g.cpg_pitch_amp * 180.0 / math.pi,
                                 doc="A_p of the pitch CPG chain, degrees")
    cpg_pitch_lag_deg = property(lambda s: s._g.cpg_pitch_lag * 180.0 / math.pi,
                                 doc="phase lag between neighbouring pitch motors, degrees")
    cpg_pitch_offset_deg = property(lambda s: s._g.cpg_pitch_offset * 180.0 / math.pi,
                                    doc="offset of the pitch CPG chain, degrees")
    cpg_roll_amp_deg = property(lambda s: s._g.cpg_roll_amp * 180.0 / math.pi,
                                doc="amplitude of the roll CPG chain, degrees")
    cpg_roll_lag_deg = property(lambda s: s._g.cpg_roll_lag * 180.0 / math.pi,
                                doc="phase lag between neighbouring roll motors, degrees")
    cpg_roll_offset_deg = property(lambda s: s._g.cpg_roll_offset * 180.0 / math.pi,
                                   doc="offset of the roll CPG chain, degrees")

    def replace(self, **kw):
        """A copy with some fields changed (amp_deg or amp, not both)."""
        d = {k: getattr(self, k) for k in self._FIELDS + self._FIELDS3 if k != "amp_deg"}
        if self._g.cpg_axes:
            d.update({k: getattr(self, k) for k in self._FIELDS_CPG})
        if "amp_deg" not in kw:
            d["amp"] = kw.pop("amp", self.amp)
        d.update(kw)
        return Gait(**d)

    def as_dict(self):
        """The planar fields as a dict (freq, amp_deg, waves, turn, cpg, ramp, cpg_w, cpg_a):
        Gait(**g.as_dict()) is g (to the rounding of amp through degrees) for a gait without
        3-D laws."""
        return {k: getattr(self, k) for k in self._FIELDS}

    def _key(self):
        g = self._g
        return (g.freq, g.amp, g.waves, g.turn, g.ramp, g.cpg, g.cpg_w, g.cpg_a, g.pitch_amp,
                g.pitch_waves, g.pitch_offset, g.pitch_phase, g.roll_amp, g.roll_waves,
                g.roll_offset, g.roll_phase, g.cpg_axes, g.cpg_pitch_amp, g.cpg_pitch_lag,
                g.cpg_pitch_offset, g.cpg_roll_amp, g.cpg_roll_lag, g.cpg_roll_offset)

    def __eq__(self, other):  # the C struct's values (amp in rad), not how they were given
        return isinstance(other, Gait) and self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    def __repr__(self):
        return "Gait(freq=%r, amp_deg=%r, waves=%r, turn=%r, cpg=%r, ramp=%r)" % (
            self.freq, self.amp_deg, self.waves, self.turn, self.cpg, self.ramp)


def _check_gait(g):
    err = _errbuf()
    st = L.lh_gait_check(byref(g), err, len(err))
    if st:
        raise GaitError(_text(err) or _status_text(st), st)


def _gait_arg(model, gait):
    if gait is None:
        return model.default_gait()
    if not isinstance(gait, Gait):
        raise TypeError("gait: expected a lighthill.Gait, got %s" % type(gait).__name__)
    return gait


def _decimal_deg(amp):
    """The decimal number of degrees that converts to amp exactly (deg * pi / 180, as the loader
    and Gait(amp_deg=...)), the shortest of 15..17 digits, or None (the model writer's rule,
    docs/model-format.md, Writing)."""
    d0 = amp * 180.0 / math.pi
    if not math.isfinite(d0):
        return None
    for p in (15, 16, 17):
        d = float("%.*g" % (p, d0))
        if d * math.pi / 180.0 == amp:
            return d
    up = dn = d0
    for _ in range(16):
        up, dn = math.nextafter(up, math.inf), math.nextafter(dn, -math.inf)
        for d in (up, dn):
            if d * math.pi / 180.0 == amp:
                return d
    return None


# ---- model ----------------------------------------------------------------------------------------
class Model:
    """A robot model (an lhModel of the library's, sized to the robot, freed with this object).
    Constant once built: build one with Model.amphibot3(), Model.load(path), Model.from_json(text)
    or model.with_hydro()."""

    __slots__ = ("_p", "_info", "_layout", "_json", "__weakref__")

    def __init__(self):
        raise TypeError("use Model.amphibot3(), Model.load(path) or Model.from_json(text)")

    @classmethod
    def _new(cls, p=None):
        """A Model owning the lhModel p (an address; None: none yet, set _p before _done)."""
        self = object.__new__(cls)
        self._p = None if p is None else c_void_p(p)
        self._json = None
        return self

    def __del__(self):
        p, self._p = getattr(self, "_p", None), None
        if p is not None and L is not None and L.lh_model_free is not None:
            L.lh_model_free(p)

    @classmethod
    def _made(cls, st, out, err):
        """The Model of a constructor's *out (raising the constructor's error)."""
        if st:
            if out.value:
                L.lh_model_free(out)
            _raise(st, _text(err), arg_error=ModelError)
        if not out.value:
            raise MemoryError("lighthill: out of memory")
        return cls._new(out.value)._done()

    def _done(self):
        self._info = L.lh_model_info(self._p)
        self._layout = L.lh_state_layout(self._p)
        return self

    @classmethod
    def amphibot3(cls):
        """AmphiBot III exactly as Table 1 and section 5.2.2 of the paper."""
        p = L.lh_model_amphibot3()
        if not p:
            raise MemoryError("lh_model_amphibot3: out of memory")
        return cls._new(p)._done()

    @classmethod
    def amphibot_like(cls, nmod):
        """An AmphiBot-III-like robot of nmod SEA modules."""
        nmod = _integer("nmod", nmod, 1, L.LH_MODEL_MAXMOD)
        err, out = _errbuf(), c_void_p()
        st = L.lh_model_amphibot_like(nmod, byref(out), err, len(err))
        return cls._made(st, out, err)

    @classmethod
    def load(cls, path):
        """Read a model file (JSON, docs/model-format.md). ModelError with the loader's message."""
        if not isinstance(path, (str, bytes, os.PathLike)):
            raise TypeError("path: expected a str or os.PathLike, got %s" % type(path).__name__)
        path = _cstr("path", os.fspath(path))
        err, out = _errbuf(), c_void_p()
        st = L.lh_model_load_file(path, byref(out), err, len(err))
        return cls._made(st, out, err)

    @classmethod
    def from_json(cls, text, filename=None):
        """Parse a model from JSON text (str or bytes); filename only names it in messages."""
        if isinstance(text, str):
            text = text.encode("utf-8")
        elif not isinstance(text, (bytes, bytearray)):
            raise TypeError("text: expected str or bytes, got %s" % type(text).__name__)
        text = bytes(text)
        if b"\0" in text:
            raise ModelError("%s: the text has a NUL byte" % (filename or "<json>"))
        err, out = _errbuf(), c_void_p()
        fn = None if filename is None else _cstr("filename", os.fspath(filename))
        st = L.lh_model_load_json(text, len(text), fn, byref(out), err, len(err))
        return cls._made(st, out, err)

    def to_json(self):
        """The model as a model file (loading it back gives a bitwise identical model)."""
        if self._json is None:
            p = L.lh_model_to_json(self._p)
            if not p:
                raise MemoryError("lh_model_to_json: out of memory")
            try:
                self._json = ctypes.string_at(p).decode("utf-8")
            finally:
                L.lh_free(p)
        return self._json

    def copy(self):
        """An independent copy of the model (the same bytes: it runs bitwise the same)."""
        p = L.lh_model_copy(self._p)
        if not p:
            raise MemoryError("lh_model_copy: out of memory")
        return Model._new(p)._done()

    def with_hydro(self, reactive=None, caudal=None, resistive=None):
        """A new model with hydrodynamic sources switched on (True) or off (False); None keeps
        this model's setting (with_hydro(reactive=False) is the CLI's --no-reactive)."""
        flags = self._info.hydro
        for on, bit, name in ((reactive, L.LH_HYDRO_REACTIVE, "reactive"),
                              (caudal, L.LH_HYDRO_CAUDAL, "caudal"),
                              (resistive, L.LH_HYDRO_RESISTIVE, "resistive")):
            if on is None:
                continue
            if not isinstance(on, (bool, np.bool_)):
                raise TypeError("%s: expected True, False or None" % name)
            flags = (flags | bit) if on else (flags & ~bit)
        m = self.copy()
        err = _errbuf()
        st = L.lh_model_set_hydro(m._p, flags, err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    def with_saturation(self, saturate=True, speed_limit=None):
        """A new model whose servos cut the PD torque to torque_limit (N m) and, with
        speed_limit (rad/s, the servo's no-load speed; None keeps the model's), to the
        torque-speed line: the CLI's --saturate, model keys motor.saturate and motor.speed_limit
        (docs/conventions.md, Servo saturation). ModelError without a torque limit."""
        if not isinstance(saturate, (bool, np.bool_)):
            raise TypeError("saturate: expected True or False")
        m = self.copy()
        w = math.nan if speed_limit is None else _finite("speed_limit", speed_limit)
        err = _errbuf()
        st = L.lh_model_set_saturation(m._p, int(bool(saturate)), w, err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    def with_quadrature(self, quadrature):
        """A new model whose lateral drag integrals (16) are "gauss" (Gauss-Legendre with the
        model's gauss_points, the paper's) or "exact" (closed form): the CLI's --quadrature."""
        if quadrature not in ("gauss", "exact"):
            raise ValueError("quadrature: %r is not 'gauss' or 'exact'" % (quadrature,))
        m = self.copy()
        err = _errbuf()
        st = L.lh_model_set_quadrature(
            m._p, L.LH_QUAD_EXACT if quadrature == "exact" else L.LH_QUAD_GAUSS, err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    def with_current(self, current, start="water"):
        """A new model in a uniform current (m/s, earth frame, z up: [u_x, u_y] or [u_x, u_y,
        u_z], each within +-100 m/s; [0, 0, 0] is still water): every fluid force of the body
        relative to the water, on the 3-D path (docs/conventions.md, Currents). start: "water"
        (a run starts at rest relative to the water, drifting with it) or "ground" (at rest over
        ground). The CLI's --current and --start-ground, model keys environment.current and
        environment.start. ModelError names a refused value."""
        u = [_finite("current", v, ModelError) for v in current]
        if len(u) == 2:
            u.append(0.0)
        if len(u) != 3:
            raise ModelError("current: expected [u_x, u_y] or [u_x, u_y, u_z] (m/s), got %d "
                             "values" % len(u))
        if start not in ("water", "ground"):
            raise ValueError("start: %r is not 'water' or 'ground'" % (start,))
        m = self.copy()
        err = _errbuf()
        cu = (ctypes.c_double * 3)(*u)
        st = L.lh_model_set_current(m._p, cu, err, len(err))
        if not st:
            st = L.lh_model_set_start_ground(m._p, int(start == "ground"), err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    def with_ground(self, z, slope_deg=0.0, slope_dir_deg=0.0, mu=None, stiffness=None,
                    damping=None, v_slip=None):
        """A new model on a ground plane (docs/conventions.md, Ground contact): the plane through
        (0, 0, z) (m, z up) rising at slope_deg degrees (0..80) towards the horizontal direction
        slope_dir_deg (degrees from +x towards +y); mu = (forward, backward, transverse), the
        Coulomb coefficients of a contact point sliding head-first, tail-first and across the
        body (0..10); stiffness K (N/m per metre of body), damping C (N s/m per metre) and v_slip
        (m/s) of the contact law. None keeps the model's value (the defaults 0.3, 1e5, 200, 0.01
        on a model without a ground). The model keys environment.ground_*, the CLI's --ground,
        --ground-slope and --mu; it runs the 3-D path. ModelError names a refused key."""
        v = {"environment.ground_z": z, "environment.ground_slope_deg": slope_deg,
             "environment.ground_slope_dir_deg": slope_dir_deg}
        if mu is not None:
            mu = list(mu)
            if len(mu) != 3:
                raise ModelError("mu: expected (forward, backward, transverse), got %d values"
                                 % len(mu))
            for k, x in zip(("forward", "backward", "transverse"), mu):
                v["environment.ground_mu_" + k] = x
        for k, x in (("stiffness", stiffness), ("damping", damping), ("v_slip", v_slip)):
            if x is not None:
                v["environment.ground_" + k] = x
        return self.with_values(v)

    @property
    def has_ground(self):
        """True when the model has a ground plane (Model.with_ground)."""
        return "ground_z" in json.loads(self.to_json()).get("environment", {})

    @property
    def current(self):
        """The model's uniform current, m/s (earth frame), as an array of 3; zeros: still
        water."""
        u = np.zeros(3)
        L.lh_model_get_current(self._p, _ptr(u))
        return u

    def with_surface(self, z):
        """A new model with a free surface, the plane z = z (m, earth frame, z up; |z| <= 1e4),
        water below and air above (docs/conventions.md, Free surface), on the 3-D path; None:
        no surface (all water). The CLI's --surface, model key environment.surface_z.
        ModelError names a refused value."""
        m = self.copy()
        err = _errbuf()
        if z is None:
            st = L.lh_model_set_surface(m._p, 0, 0.0, err, len(err))
        else:
            st = L.lh_model_set_surface(m._p, 1, _finite("surface_z", z, ModelError), err,
                                        len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    @property
    def surface(self):
        """The free surface's height z, m (earth frame), or None: all water."""
        z = ctypes.c_double()
        return z.value if L.lh_model_get_surface(self._p, ctypes.byref(z)) else None

    def with_values(self, values):
        """A new model with numeric values of its model file set by key (lh_model_set_values):
        {"segment.length[7]": 0.25, "fluid.cd": 2.0, "motor.kp": 40}; group.key sets the value or
        every item, group.key[i] item i from the head (docs/model-format.md). ModelError names
        the key of a value the rules refuse or a key the file does not have."""
        keys = [_cstr("values: key", str(k)) for k in values]
        vals = [_finite(str(k), v, ModelError) for k, v in values.items()]
        n = len(keys)
        ck = (ctypes.c_char_p * max(n, 1))(*keys)
        cv = (ctypes.c_double * max(n, 1))(*vals)
        m = self.copy()
        err = _errbuf()
        st = L.lh_model_set_values(self._p, n, ck, cv, m._p, err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    @property
    def quadrature(self):
        """"gauss" or "exact": how the lateral drag integrals (16) are computed."""
        return "exact" if self._info.quadrature == L.LH_QUAD_EXACT else "gauss"

    def default_gait(self):
        """The model file's gait (AmphiBot III: 1 Hz, 25 deg, 0.5 waves, no turn, the law)."""
        g = Gait._from_c(L.lh_model_gait(self._p))  # the model's lhGait, bit for bit
        g._amp_deg = _decimal_deg(g._g.amp)
        return g

    def value(self, key):
        """A numeric value of the model by its model-file key (lh_model_get_value, in the key's
        unit): "fluid.cd", "segment.length[7]", "joint.offset[2]" (a derived value too), or
        group.key for items that all agree. ModelError for a key the file does not have."""
        v = ctypes.c_double(0.0)
        err = _errbuf()
        st = L.lh_model_get_value(self._p, _cstr("key", str(key)), byref(v), err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return v.value

    def joint_axis(self, joint):
        """The unit axis a_j of joint j (1..njnt), as a tuple (lh_model_joint_axis)."""
        j = _integer("joint", joint, 1, self.njnt)
        a = (ctypes.c_double * 3)()
        L.lh_model_joint_axis(self._p, j, a)
        return tuple(a)

    def motor_law(self, motor):
        """"yaw", "pitch" or "roll": the law that drives motor i (1..nmotor) (docs/3d.md,
        Gaits; lh_model_motor_law)."""
        i = _integer("motor", motor, 1, self.nmotor)
        return ("yaw", "pitch", "roll")[L.lh_model_motor_law(self._p, i)]

    is_3d = property(lambda s: bool(L.lh_model_is_3d(s._p)),
                     doc="the 3-D path runs this model (lh_model_is_3d, docs/3d.md)")

    def stable_dt(self):
        """(dt, joint): the longest RK4 step lh_run_check accepts for this model, s, and the
        joint (1..n) that sets it (inf, 0 when no joint is stiff)."""
        j = c_int(0)
        return L.lh_stable_dt(self._p, byref(j)), j.value

    name = property(lambda s: L.lh_model_name(s._p).decode("utf-8"), doc="the model's name")
    nmod = property(lambda s: s._info.nmod, doc="modules")
    njnt = property(lambda s: s._info.njnt, doc="joints n")
    nbody = property(lambda s: s._info.nbody, doc="bodies n + 1")
    nmotor = property(lambda s: s._info.nmotor, doc="motor joints M")
    nq = property(lambda s: s._info.nq, doc="length of the state q")
    total_mass = property(lambda s: s._info.total_mass, doc="kg")
    total_length = property(lambda s: s._info.total_length, doc="nose to tail tip, straight, m")
    torque_limit = property(lambda s: s._info.torque_limit, doc="servo peak torque, N m (0: none)")
    ngauss = property(lambda s: s._info.ngauss, doc="Gauss points per segment")
    hydro = property(lambda s: {"reactive": bool(s._info.hydro & L.LH_HYDRO_REACTIVE),
                                "caudal": bool(s._info.hydro & L.LH_HYDRO_CAUDAL),
                                "resistive": bool(s._info.hydro & L.LH_HYDRO_RESISTIVE)},
                     doc="hydrodynamic sources in force")

    @property
    def layout(self):
        """Where each block of the state q starts: a dict of lhStateLayout."""
        return {k: getattr(self._layout, k) for k, _ in L.lhStateLayout._fields_}

    def __repr__(self):
        return "<lighthill.Model %s: %d modules, %d joints, %d motors>" % (
            self.name, self.nmod, self.njnt, self.nmotor)


def _model_arg(model):
    if not isinstance(model, Model):
        raise TypeError("model: expected a lighthill.Model, got %s" % type(model).__name__)
    return model


def _run_check(model, g, dt):
    err = _errbuf()
    _check(L.lh_run_check(model._p, byref(g), dt, err, len(err)), err)


def _gait_model_check(model, g):
    err = _errbuf()
    _check(L.lh_gait_model_check(model._p, byref(g), err, len(err)), err)


_INTEGRATORS = {"rk4": L.LH_INT_RK4, "dp54": L.LH_INT_DP54}


def _run_check_opts(model, g, o):
    err = _errbuf()
    _check(L.lh_run_check_opts(model._p, byref(g), byref(o), err, len(err)), err)


_SERVOS = {"pd": 0, "ideal": 1}  # LH_SERVO_PD, LH_SERVO_IDEAL


def _run_opts(duration, dt, stop_distance, integrator="rk4", rtol=None, atol=None, servo="pd"):
    """The lhRunOpts of a run, checked by lh_run_limits_check (the CLI's limits: OptionError for
    duration and stop_distance, GaitError for dt) and the names of integrator and servo."""
    if not isinstance(servo, str) or servo not in _SERVOS:
        raise OptionError("servo: %r is not 'pd' or 'ideal'" % (servo,))
    if not isinstance(integrator, str) or integrator not in _INTEGRATORS:
        raise OptionError("integrator: %r is not 'rk4' or 'dp54'" % (integrator,))
    if integrator == "rk4" and (rtol is not None or atol is not None):
        raise OptionError("rtol/atol: only with integrator='dp54' (RK4 has a fixed step, dt)")
    o = L.lh_run_opts_default()
    o.duration = _real("duration", duration)
    o.dt = _real("dt", dt)
    o.stop_distance = _real("stop_distance", stop_distance)
    err = _errbuf()
    _check(L.lh_run_limits_check(byref(o), err, len(err)), err)
    o.integrator = _INTEGRATORS[integrator]
    if rtol is not None:
        o.rtol = _finite("rtol", rtol, OptionError)
    if atol is not None:
        o.atol = _finite("atol", atol, OptionError)
    o.servo = _SERVOS[servo]
    return o


def _servo_check(servo, saturate):
    if servo == "ideal" and saturate is True:
        raise OptionError("servo='ideal' follows its set points with no limit: saturate=True does "
                         "not apply (use servo='pd')")


def _saturated(model, saturate):
    if saturate is None or saturate is False:
        return model
    if saturate is not True:
        raise TypeError("saturate: expected True, False or None")
    return model.with_saturation(True)
