# SPDX-License-Identifier: MIT
"""lighthill: Python bindings of the swimming-robot simulator (liblighthill, ctypes + numpy).

    import lighthill as lh
    m = lh.Model.amphibot3()
    r = lh.swim(m, lh.Gait(freq=0.8, amp_deg=30), duration=5)
    print(r.speed_mps, r.thrust_caudal_n)

See docs/python.md. The library is found through $LIGHTHILL_LIBRARY, the source tree's
build/liblighthill.so, the installed one (lighthill/_install.py), then ctypes.util.find_library.
"""
try:
    import numpy as _numpy  # noqa: F401 (not lighthill.numpy: only the names of __all__ are ours)
except ImportError as _e:
    raise ImportError("lighthill needs numpy (Debian: apt-get install python3-numpy): %s" % _e) \
        from None

from ._errors import DivergedError, GaitError, LighthillError, ModelError, OptionError
from . import _lib
from ._api import (SWEEP_COLUMNS, SWEEP_COLUMNS_3D, THRUST_COMPONENTS, FitResult, Gait,
                   LateralResult, Model, OptimizeResult, Result, Simulation, SweepResult,
                   SwimResult, accel, accel3d, fit, lateral, optimize, record, swim, sweep,
                   thrust_cycle)
from ._recording import RecordingResult, load_recording
from ._batch import Batch

del _numpy


def __getattr__(name):
    """lighthill.envs and its SwimEnv and VectorSwimEnv, imported on first use (docs/envs.md):
    `import lighthill` stays as fast as it was, and Gymnasium, when it is installed, is imported
    (and the environment ids registered) only with the environments."""
    if name in ("envs", "SwimEnv", "VectorSwimEnv"):
        import importlib
        envs = importlib.import_module(".envs", __name__)
        return envs if name == "envs" else getattr(envs, name)
    raise AttributeError("module 'lighthill' has no attribute %r" % name)


__version__ = _lib.VERSION
LIBRARY = _lib.LIBRARY_PATH  # the path of the liblighthill that was loaded

__all__ = ["__version__", "LIBRARY", "LighthillError", "ModelError", "GaitError",
           "OptionError", "DivergedError", "Model", "Gait", "Simulation", "Batch", "Result",
           "SweepResult", "SwimResult", "LateralResult", "swim", "accel", "accel3d", "sweep", "lateral", "thrust_cycle",
           "record", "RecordingResult", "load_recording", "optimize", "OptimizeResult", "fit", "FitResult", "THRUST_COMPONENTS",
           "SWEEP_COLUMNS", "SWEEP_COLUMNS_3D", "SwimEnv", "VectorSwimEnv"]
