# SPDX-License-Identifier: MIT
"""ctypes binding of liblighthill: finding the library, the small structs, the prototypes.

Nothing here is public API; lighthill/__init__.py re-exports what users need.
"""
import ctypes
import ctypes.util
import os
from ctypes import (POINTER, Structure, c_char, c_char_p, c_double, c_int, c_long, c_size_t,
                    c_void_p)

# Constants of include/lighthill/lighthill.h and io.h (checked below through the sizes and
# offsets the library reports). No cap on modules: models and data are the library's, sized to
# the robot (lh_model_new, lh_data_new; docs/api.md, Ownership).
LH_ERRLEN = 512
LH_MODEL_MAXMOD = 10000000  # lh_model_new's bound against unbounded allocation

LH_OK = 0
LH_ERR_ARG = -1
LH_ERR_MODEL = -2
LH_ERR_DIVERGED = -3
LH_ERR_SINGULAR = -4
LH_ERR_PARSE = -5
LH_ERR_IO = -6
LH_ERR_NOMEM = -7
LH_ERR_STOPPED = -8

LH_HYDRO_REACTIVE = 1
LH_HYDRO_CAUDAL = 2
LH_HYDRO_RESISTIVE = 4

LH_CTRL_GAIT = 0
LH_CTRL_SETPOINT = 1
LH_CTRL_TORQUE = 2
LH_CTRL_IDEAL = 3  # the ideal servo: the motors on the gait's set points exactly


# ---- the small structs (mirrors of the C declarations; sizes checked at import) ----------------
class lhGait(Structure):
    _fields_ = [("freq", c_double), ("amp", c_double), ("waves", c_double), ("turn", c_double),
                ("ramp", c_double), ("cpg", c_int), ("cpg_w", c_double), ("cpg_a", c_double),
                ("pitch_amp", c_double), ("pitch_waves", c_double), ("pitch_offset", c_double),
                ("pitch_phase", c_double), ("roll_amp", c_double), ("roll_waves", c_double),
                ("roll_offset", c_double), ("roll_phase", c_double), ("cpg_axes", c_int),
                ("cpg_pitch_amp", c_double), ("cpg_pitch_lag", c_double),
                ("cpg_pitch_offset", c_double), ("cpg_roll_amp", c_double),
                ("cpg_roll_lag", c_double), ("cpg_roll_offset", c_double)]


class lhObs(Structure):
    _fields_ = [("kinetic", c_double), ("spring", c_double), ("impulse", c_double * 3),
                ("p_motor", c_double), ("p_spring", c_double), ("p_drag", c_double),
                ("p_caudal", c_double), ("thrust", (c_double * 2) * 4),
                ("max_motor_torque", c_double), ("p_motor_positive", c_double),
                ("saturated", c_int), ("thrust_z", c_double * 4),
                ("immersed_fraction", c_double), ("ground_normal", c_double),
                ("ground_friction", c_double)]


class lhPeriodStat(Structure):
    _fields_ = [("k", c_int), ("t_end", c_double), ("speed", c_double), ("dir", c_double * 2),
                ("speed_head", c_double), ("max_motor_torque", c_double),
                ("power_motor", c_double), ("power_motor_positive", c_double),
                ("power_drag", c_double), ("power_caudal", c_double), ("power_spring", c_double),
                ("cost_of_transport", c_double), ("energy_per_m", c_double),
                ("efficiency", c_double), ("saturated_fraction", c_double),
                ("vz", c_double), ("pitch", c_double), ("dir3", c_double * 3),
                ("speed_water", c_double), ("roll", c_double),
                ("ground_normal", c_double), ("ground_friction", c_double)]


class lhResult(Structure):
    _fields_ = [("t_end", c_double), ("x", c_double), ("y", c_double), ("yaw", c_double),
                ("speed", c_double), ("speed_head", c_double), ("dir", c_double * 2),
                ("thrust", c_double * 4), ("max_motor_torque", c_double), ("radius", c_double),
                ("center", c_double * 2), ("periods", c_int), ("status", c_int),
                ("rhs_evals", c_long), ("steps", c_long), ("rejected", c_long)]


class lhRunOpts(Structure):
    _fields_ = [("duration", c_double), ("dt", c_double), ("stop_distance", c_double),
                ("on_sample", c_void_p), ("on_period", c_void_p), ("user", c_void_p),
                ("every", c_int), ("integrator", c_int), ("rtol", c_double), ("atol", c_double),
                ("servo", c_int)]


class lhModelInfo(Structure):
    _fields_ = [("nmod", c_int), ("njnt", c_int), ("nbody", c_int), ("nmotor", c_int),
                ("nq", c_int), ("total_mass", c_double), ("total_length", c_double),
                ("torque_limit", c_double), ("hydro", c_int), ("ngauss", c_int),
                ("quadrature", c_int)]


class lhExpResult(Structure):
    _fields_ = [("res", lhResult), ("last", lhPeriodStat), ("torque_limited", c_int),
                ("warnings", c_int), ("weight_power", c_double)]


class lhStateLayout(Structure):
    _fields_ = [(k, c_int) for k in ("pose", "twist", "r", "rdot", "cpg", "ncpg", "nq")]


class lhLateral(Structure):  # the arrays are the caller's (cap entries each)
    _fields_ = [("cycle", c_long), ("np", c_int), ("samples", c_long), ("dir", c_double * 2),
                ("head_mean", c_double * 2), ("cap", c_int), ("arc", c_void_p),
                ("lat_max", c_void_p), ("lat_half_range", c_void_p), ("dir3", c_double * 3),
                ("head_mean_z", c_double), ("vert_max", c_void_p),
                ("vert_half_range", c_void_p)]


class lhModelFault(Structure):
    _fields_ = [("body", c_int), ("joint", c_int), ("module", c_int), ("field", c_char * 32),
                ("msg", c_char * LH_ERRLEN), ("rule", c_char * LH_ERRLEN)]


class lhDataOffsets(Structure):
    _fields_ = [(k, c_size_t) for k in ("time", "nq", "q", "gait", "ctrl_mode", "ctrl", "rd",
                                         "tau", "pose", "eta", "H", "rddot", "msg")]


class lhRecording(Structure):
    _fields_ = [("interval", c_double), ("cap", c_long), ("t", c_void_p), ("x", c_void_p),
                ("y", c_void_p), ("thrust", c_void_p), ("pcap", c_long), ("periods", c_void_p),
                ("np", c_int), ("n", c_long), ("nperiods", c_long), ("z", c_void_p),
                ("stride", c_int)]


LH_OPT_MAXVAR = 16
LH_OPT_KEYLEN = 96


class lhOptVar(Structure):
    _fields_ = [("kind", c_int), ("key", c_char * LH_OPT_KEYLEN), ("lo", c_double),
                ("hi", c_double)]


class lhOptProblem(Structure):
    _fields_ = [("objective", c_int), ("nvar", c_int), ("var", lhOptVar * LH_OPT_MAXVAR),
                ("base", lhGait), ("run", lhRunOpts), ("torque_constraint", c_int),
                ("max_evals", c_long), ("design", c_long), ("starts", c_int), ("xtol", c_double),
                ("seed", ctypes.c_ulonglong), ("threads", c_int), ("min_speed", c_double),
                ("roll_weight", c_double)]


class lhOptEval(Structure):
    _fields_ = [("start", c_int), ("k", c_long), ("x", c_double * LH_OPT_MAXVAR),
                ("gait", lhGait), ("r", lhExpResult), ("objective", c_double),
                ("torque_margin", c_double), ("feasible", c_int)]


class lhOptResult(Structure):
    _fields_ = [("best", lhOptEval), ("found", c_int), ("evaluations", c_long),
                ("design", c_long), ("starts", c_int), ("nlopt_status", c_int * 64)]


LH_FIT_MAXPAR = 16
LH_FIT_KEYLEN = 96
LH_FIT_NQ = 5
LH_FIT_MAXROWS = 100000
LH_FIT_MAXSIMS = 1000000


class lhFitParam(Structure):
    _fields_ = [("key", c_char * LH_FIT_KEYLEN), ("lo", c_double), ("hi", c_double),
                ("x0", c_double)]


class lhFitRow(Structure):
    _fields_ = [("gait", lhGait), ("duration", c_double), ("value", c_double * LH_FIT_NQ),
                ("sigma", c_double * LH_FIT_NQ)]


class lhFitProblem(Structure):
    _fields_ = [("npar", c_int), ("par", lhFitParam * LH_FIT_MAXPAR), ("nrow", c_long),
                ("rows", POINTER(lhFitRow)), ("run", lhRunOpts), ("max_sims", c_long),
                ("ftol", c_double), ("xtol", c_double), ("fd_step", c_double),
                ("rcond", c_double), ("threads", c_int)]


_NP2 = LH_FIT_MAXPAR * LH_FIT_MAXPAR


class lhFitResult(Structure):
    _fields_ = [("npar", c_int), ("nres", c_long), ("x", c_double * LH_FIT_MAXPAR),
                ("x0", c_double * LH_FIT_MAXPAR), ("se", c_double * LH_FIT_MAXPAR),
                ("cov", c_double * _NP2), ("corr", c_double * _NP2),
                ("at_bound", c_int * LH_FIT_MAXPAR), ("chi2", c_double),
                ("chi2_start", c_double), ("chi2_red", c_double), ("weighted", c_int),
                ("sims", c_long), ("evaluations", c_int), ("jacobians", c_int), ("info", c_int),
                ("converged", c_int), ("info_text", c_char * 128),
                ("sv", c_double * LH_FIT_MAXPAR), ("null_vec", c_double * LH_FIT_MAXPAR),
                ("identifiable", c_int), ("identifiability", c_char * LH_ERRLEN)]


# lh_sizeof(which): 0 lhModel, 1 lhData, then these
_SIZEOF = {2: lhGait, 3: lhObs, 4: lhResult, 5: lhRunOpts, 6: lhPeriodStat, 7: lhModelInfo,
           8: lhExpResult, 9: lhStateLayout, 10: lhLateral, 11: lhModelFault, 12: lhDataOffsets,
           14: lhRecording, 15: lhOptVar, 16: lhOptProblem, 17: lhOptEval, 18: lhOptResult,
           19: lhFitParam, 20: lhFitRow, 21: lhFitProblem, 22: lhFitResult}


# ---- finding the library ------------------------------------------------------------------------
def _candidates():
    """(how, path) in the order they are tried."""
    here = os.path.dirname(os.path.abspath(__file__))
    yield "the source tree's build", os.path.normpath(
        os.path.join(here, "..", "..", "build", "liblighthill.so"))
    # beside the package's modules: a copy shipped in the package (`pip install ./python`)
    yield "the package's own copy", os.path.join(here, "liblighthill.so.2")
    try:
        from ._install import LIBRARY  # written by `cmake --install`
        yield "the installed library (lighthill/_install.py)", LIBRARY
    except ImportError:
        yield "lighthill/_install.py", None  # absent: not installed by cmake --install
    name = ctypes.util.find_library("lighthill")
    if name:
        yield "ctypes.util.find_library('lighthill')", name


def _load():
    env = os.environ.get("LIGHTHILL_LIBRARY")
    if env:  # an explicit choice: it loads or the import fails, no silent fallback
        try:
            return ctypes.CDLL(env), env
        except OSError as e:
            raise ImportError("lighthill: cannot load the library named by LIGHTHILL_LIBRARY=%r: %s"
                              % (env, e)) from None
    tried = ["LIGHTHILL_LIBRARY (not set)"]
    for how, path in _candidates():
        if path is None:
            tried.append("%s (absent: not an installed package)" % how)
            continue
        if os.path.sep in path and not os.path.exists(path):
            tried.append("%s: %s (no such file)" % (how, path))
            continue
        try:
            return ctypes.CDLL(path), path
        except OSError as e:
            tried.append("%s: %s (%s)" % (how, path, e))
    if not any("find_library" in t for t in tried):
        tried.append("ctypes.util.find_library('lighthill') (found nothing)")
    raise ImportError("lighthill: cannot find liblighthill (build it with cmake, or set "
                      "LIGHTHILL_LIBRARY to its path); tried:\n  " + "\n  ".join(tried))


lib, LIBRARY_PATH = _load()


def _proto(name, restype, *argtypes):
    try:
        f = getattr(lib, name)
    except AttributeError:
        raise ImportError("lighthill: %s (%s) lacks the function %s: is it an older version?"
                          % (LIBRARY_PATH, "liblighthill", name)) from None
    f.restype = restype
    f.argtypes = list(argtypes)
    return f


P = c_void_p  # lhModel*, lhData*, double*: opaque pointers from numpy buffers
PD = POINTER(c_double)

lh_version = _proto("lh_version", c_char_p)
lh_sizeof = _proto("lh_sizeof", c_size_t, c_int)
lh_status_str = _proto("lh_status_str", c_char_p, c_int)
lh_free = _proto("lh_free", None, c_void_p)
PP = POINTER(c_void_p)  # lhModel** out
lh_model_amphibot3 = _proto("lh_model_amphibot3", c_void_p)
lh_model_amphibot_like = _proto("lh_model_amphibot_like", c_int, c_int, PP, c_char_p, c_size_t)
lh_model_copy = _proto("lh_model_copy", c_void_p, P)
lh_model_free = _proto("lh_model_free", None, P)
lh_model_equal = _proto("lh_model_equal", c_int, P, P)
lh_data_new = _proto("lh_data_new", c_void_p, P)
lh_data_free = _proto("lh_data_free", None, P)
lh_midline_size = _proto("lh_midline_size", c_int, P)
lh_model_set_hydro = _proto("lh_model_set_hydro", c_int, P, c_int, c_char_p, c_size_t)
lh_model_set_saturation = _proto("lh_model_set_saturation", c_int, P, c_int, c_double, c_char_p,
                                 c_size_t)
lh_model_info = _proto("lh_model_info", lhModelInfo, P)
lh_state_layout = _proto("lh_state_layout", lhStateLayout, P)
lh_data_offsets = _proto("lh_data_offsets", lhDataOffsets)
lh_model_load_json = _proto("lh_model_load_json", c_int, c_char_p, c_size_t, c_char_p, PP,
                            c_char_p, c_size_t)
lh_model_load_file = _proto("lh_model_load_file", c_int, c_char_p, PP, c_char_p, c_size_t)
lh_model_to_json = _proto("lh_model_to_json", c_void_p, P)  # c_void_p: freed with lh_free
lh_model_name = _proto("lh_model_name", c_char_p, P)
lh_model_gait = _proto("lh_model_gait", lhGait, P)
lh_model_get_value = _proto("lh_model_get_value", c_int, P, c_char_p, POINTER(c_double), c_char_p,
                            c_size_t)
lh_model_joint_axis = _proto("lh_model_joint_axis", c_int, P, c_int, POINTER(c_double))
lh_model_motor_law = _proto("lh_model_motor_law", c_int, P, c_int)
lh_gait_default = _proto("lh_gait_default", lhGait)
lh_gait_check = _proto("lh_gait_check", c_int, POINTER(lhGait), c_char_p, c_size_t)
lh_data_reset = _proto("lh_data_reset", c_int, P, P, POINTER(lhGait))
lh_accel = _proto("lh_accel", c_int, P, P, P, P, P, P, P, P)
lh_accel_hybrid = _proto("lh_accel_hybrid", c_int, P, P, P, P, P, P, P, P, P)
lh_step = _proto("lh_step", c_int, P, P, c_double)
lh_forward = _proto("lh_forward", c_int, P, P, c_double, P, P)
lh_observe = _proto("lh_observe", c_int, P, P, POINTER(lhObs))
LH_INT_RK4, LH_INT_DP54 = 0, 1
LH_QUAD_GAUSS, LH_QUAD_EXACT = 0, 1
lh_run_check = _proto("lh_run_check", c_int, P, POINTER(lhGait), c_double, c_char_p, c_size_t)
lh_run_check_opts = _proto("lh_run_check_opts", c_int, P, POINTER(lhGait), POINTER(lhRunOpts),
                           c_char_p, c_size_t)
lh_model_set_quadrature = _proto("lh_model_set_quadrature", c_int, P, c_int, c_char_p, c_size_t)
lh_model_set_current = _proto("lh_model_set_current", c_int, P, P, c_char_p, c_size_t)
lh_model_get_current = _proto("lh_model_get_current", None, P, P)
lh_model_set_surface = _proto("lh_model_set_surface", c_int, P, c_int, c_double, c_char_p,
                              c_size_t)
lh_model_get_surface = _proto("lh_model_get_surface", c_int, P, P)
lh_model_set_start_ground = _proto("lh_model_set_start_ground", c_int, P, c_int, c_char_p,
                                   c_size_t)
lh_stable_dt = _proto("lh_stable_dt", c_double, P, POINTER(c_int))
lh_run_opts_default = _proto("lh_run_opts_default", lhRunOpts)
lh_midline = _proto("lh_midline", c_int, P, P, P, P, P)
lh_model_is_3d = _proto("lh_model_is_3d", c_int, P)
lh_head_pose = _proto("lh_head_pose", None, P, P, P, P, P)
lh_run_experiment = _proto("lh_run_experiment", c_int, P, P, POINTER(lhGait), POINTER(lhRunOpts),
                           c_void_p, c_void_p, POINTER(lhExpResult))
lh_sweep_status = _proto("lh_sweep_status", c_char_p, POINTER(lhExpResult))
lh_warning_name = _proto("lh_warning_name", c_char_p, c_int)
lh_sweep = _proto("lh_sweep", c_int, P, POINTER(lhGait), c_long, POINTER(lhRunOpts), c_int,
                  POINTER(lhExpResult), c_void_p, c_void_p, c_char_p, c_size_t)
lh_lateral = _proto("lh_lateral", c_int, P, P, POINTER(lhGait), c_double, c_long,
                    POINTER(lhLateral))
lh_record_frames = _proto("lh_record_frames", c_long, c_double, c_double)
lh_record = _proto("lh_record", c_int, P, P, POINTER(lhGait), POINTER(lhRunOpts),
                   POINTER(lhRecording), POINTER(lhExpResult))
lh_cycle_samples = _proto("lh_cycle_samples", c_long, POINTER(lhGait), c_double)
lh_thrust_cycle = _proto("lh_thrust_cycle", c_int, P, P, POINTER(lhGait), c_double, c_long, c_long,
                         P, P, POINTER(c_long), P)
lh_thrust_cycle3d = _proto("lh_thrust_cycle3d", c_int, P, P, POINTER(lhGait), c_double, c_long,
                           c_long, P, P, P, POINTER(c_long), P)
lh_impulse6 = _proto("lh_impulse6", None, P, P, P)
lh_accel3d = _proto("lh_accel3d", c_int, P, P, P, P, P, P, P, P, P)
lh_accel3d_hybrid = _proto("lh_accel3d_hybrid", c_int, P, P, P, P, P, P, P, P, P, P)
lh_midline3d = _proto("lh_midline3d", c_int, P, P, P, P, P, P)

# the checks every front end shares (include/lighthill/lighthill.h, experiments.h)
lh_gait_model_check = _proto("lh_gait_model_check", c_int, P, POINTER(lhGait), c_char_p, c_size_t)
lh_run_limits_check = _proto("lh_run_limits_check", c_int, POINTER(lhRunOpts), c_char_p,
                             c_size_t)
lh_ctrl_check = _proto("lh_ctrl_check", c_int, P, c_int, c_char_p, c_size_t)
lh_cycle_check = _proto("lh_cycle_check", c_int, P, POINTER(lhGait), c_double, c_long, c_char_p,
                        c_size_t)
lh_sweep_size_check = _proto("lh_sweep_size_check", c_int, c_double, c_char_p, c_size_t)
lh_accel_output_check = _proto("lh_accel_output_check", c_int, P, P, P, P, c_char_p, c_size_t)

OPT_EVAL_FN = ctypes.CFUNCTYPE(c_int, c_void_p, POINTER(lhOptEval), c_void_p)
lh_model_set_values = _proto("lh_model_set_values", c_int, P, c_int, POINTER(c_char_p),
                             POINTER(c_double), P, c_char_p, c_size_t)
lh_optimize_available = _proto("lh_optimize_available", c_int)
lh_opt_problem_default = _proto("lh_opt_problem_default", lhOptProblem)
lh_opt_check = _proto("lh_opt_check", c_int, P, POINTER(lhOptProblem), c_char_p, c_size_t)
lh_optimize = _proto("lh_optimize", c_int, P, POINTER(lhOptProblem), OPT_EVAL_FN, c_void_p,
                     POINTER(lhOptResult), c_char_p, c_size_t)

FIT_FN = ctypes.CFUNCTYPE(c_int, c_void_p, c_long, c_double)
lh_fit_available = _proto("lh_fit_available", c_int)
lh_fit_problem_default = _proto("lh_fit_problem_default", lhFitProblem)
lh_fit_quantity_name = _proto("lh_fit_quantity_name", c_char_p, c_int)
lh_fit_check = _proto("lh_fit_check", c_int, P, POINTER(lhFitProblem), c_char_p, c_size_t)
lh_fit = _proto("lh_fit", c_int, P, POINTER(lhFitProblem), FIT_FN, c_void_p, POINTER(lhFitResult),
                P, c_char_p, c_size_t)

# robots stepped in lockstep (lhBatchSim, experiments.h)
class lhBatchSimArrays(Structure):
    _fields_ = [("n", c_int), ("nq", c_int), ("nmotor", c_int), ("njnt", c_int),
                ("q", c_void_p), ("time", c_void_p), ("ctrl", c_void_p), ("tau", c_void_p),
                ("mode", c_void_p), ("gait", c_void_p), ("status", c_void_p)]


_SIZEOF[26] = lhBatchSimArrays
lh_batchsim_new = _proto("lh_batchsim_new", c_int, P, c_int, POINTER(lhGait), c_int, PP,
                         c_char_p, c_size_t)
lh_batchsim_free = _proto("lh_batchsim_free", None, P)
lh_batchsim_arrays = _proto("lh_batchsim_arrays", lhBatchSimArrays, P)
lh_batchsim_configure = _proto("lh_batchsim_configure", c_int, P, c_int, c_int, c_char_p,
                               c_size_t)
lh_batchsim_step = _proto("lh_batchsim_step", c_int, P, c_double, c_long, c_void_p, c_char_p,
                          c_size_t)
lh_batchsim_reset = _proto("lh_batchsim_reset", c_int, P, c_void_p, POINTER(lhGait), c_char_p,
                           c_size_t)
lh_batchsim_observe = _proto("lh_batchsim_observe", c_int, P, c_void_p)
lh_batchsim_robot = _proto("lh_batchsim_robot", c_void_p, P, c_int)
lh_batchsim_message = _proto("lh_batchsim_message", c_char_p, P, c_int)

VERSION = lh_version().decode()


def _check_layout():
    if not VERSION.startswith("2."):
        raise ImportError("lighthill: %s is version %s; this package needs the v2 API (2.x)"
                          % (LIBRARY_PATH, VERSION))
    for which, S in _SIZEOF.items():
        want, have = lh_sizeof(which), ctypes.sizeof(S)
        if want != have:
            raise ImportError("lighthill: struct %s is %d bytes in %s but %d in the Python "
                              "binding: the library and the package do not match (rebuild both "
                              "from one source tree)" % (S.__name__, want, LIBRARY_PATH, have))
    off = lh_data_offsets()  # q, ctrl, rd, tau, pose, eta, H, rddot: pointer fields
    ptrs = ("q", "ctrl", "rd", "tau", "pose", "eta", "H", "rddot")
    if (lh_sizeof(1) < off.msg + LH_ERRLEN
            or any(getattr(off, k) % 8 for k in ("time", "gait") + ptrs)
            or any(getattr(off, k) + ctypes.sizeof(c_void_p) > lh_sizeof(1) for k in ptrs)):
        raise ImportError("lighthill: the lhData layout of %s is not the one this binding "
                          "expects" % LIBRARY_PATH)
    return off


DATA_OFFSETS = _check_layout()
