# SPDX-License-Identifier: MIT
"""The exceptions of the lighthill package."""


class LighthillError(RuntimeError):
    """An error reported by the lighthill library; str() is the library's message."""

    def __init__(self, message, status=None):
        super().__init__(message)
        self.message = message
        self.status = status  # the library's status code (LH_ERR_*), or None


class ModelError(LighthillError, ValueError):
    """A model file or model value that the library refuses (unreadable file, not JSON, a rule
    broken: the message names the file, the key and the rule)."""


class GaitError(LighthillError, ValueError):
    """A gait or a time step that the library refuses (lh_gait_check, lh_run_check, LH_ERR_ARG),
    a gait law the model has no motor for (lh_gait_model_check)."""


class OptionError(LighthillError, ValueError):
    """A run option that the library refuses: the integrator, the servo or the control mode for
    this model, DP54 tolerances, and the size limits every front end shares (duration, stop
    distance, cycle, the number of gaits of a sweep; lh_run_limits_check, lh_cycle_check,
    lh_sweep_size_check). The message names the option in this package's terms."""


class DivergedError(LighthillError):
    """A step diverged (NaN/Inf/blow-up) or met a singular inertia.

    time: the simulated time of the last good state, s; message: the library's message (it says
    when and in which body or joint)."""

    def __init__(self, message, time=float("nan"), status=None):
        super().__init__(message, status)
        self.time = time
