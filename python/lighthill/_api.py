# SPDX-License-Identifier: MIT
"""The Python API of lighthill over liblighthill (ctypes). No physics here: arguments are checked
and converted, the library computes, and its statuses become exceptions.

Its parts, by topic: _common (messages, statuses, argument checks, the lhData wrapper), _results,
_model (Model, Gait), _sim (swim, accel, Simulation, lateral, thrust_cycle, record), _sweep,
_optimize, _fit. Every name they define is importable from here too, as it was when this module
held them all."""
from ._errors import DivergedError, GaitError, LighthillError, ModelError, OptionError  # noqa: F401
from ._common import (SWEEP_COLUMNS, SWEEP_COLUMNS_3D, THRUST_COMPONENTS, _C_INT,  # noqa: F401
                      _C_LONG, _C_ULLONG, _Data, _ENERGY, _MAX_STEPS, _OPTION_FIELDS,  # noqa: F401
                      _array, _check, _cstr, _errbuf, _errbuf_of, _finite, _integer,  # noqa: F401
                      _ptr, _raise, _real, _status_text, _text, _warning_names)  # noqa: F401
from ._results import (LateralResult, Result, SwimResult, _POWERS, _nan_if_not_finite,  # noqa: F401
                       _regroup)  # noqa: F401
from ._model import (Gait, Model, _Conflict, _INTEGRATORS, _SERVOS, _check_gait,  # noqa: F401
                     _decimal_deg, _gait_arg, _gait_model_check, _model_arg,  # noqa: F401
                     _run_check, _run_check_opts, _run_opts, _saturated, _servo_check)  # noqa: F401
from ._sim import (Simulation, _CTRL, _CTRL_NAME, _accel_output_check, _cycle_args,  # noqa: F401
                   _data_msg, _data_time, accel, accel3d, lateral, record, swim,  # noqa: F401
                   thrust_cycle)  # noqa: F401
from ._sweep import (SweepResult, _FORWARD, _result_arrays, _result_columns,  # noqa: F401
                     _sweep_to_file, sweep)  # noqa: F401
from ._optimize import OptimizeResult, _OPT_GAIT, _OPT_MODEL, optimize  # noqa: F401
from ._fit import (FitResult, _FIT_GAIT, _FIT_LAWS, _NUMBER, _fit_column_ok,  # noqa: F401
                   _fit_columns_known, _fit_csv, _fit_data, _fit_quantities,  # noqa: F401
                   _fit_where, fit)  # noqa: F401

__all__ = ["Model", "Gait", "Simulation", "Result", "SweepResult", "SwimResult", "LateralResult",
           "swim", "accel", "accel3d", "sweep", "lateral", "thrust_cycle", "THRUST_COMPONENTS",
           "SWEEP_COLUMNS", "SWEEP_COLUMNS_3D"]
