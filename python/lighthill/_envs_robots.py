# SPDX-License-Identifier: MIT
"""The robots of lighthill.envs (docs/envs.md): _Robots, n robots of one model over a
lighthill.Batch, the one class of the environments that drives the simulator. Package-private."""
import numpy as np

from ._batch import Batch


class _Robots:
    """n robots of one model stepped in lockstep, their state read and their inputs written as
    numpy arrays of shape (n, ...). The only class of lighthill.envs that calls the simulator:
    a lighthill.Batch (the library's lhBatchSim, one worker thread), each robot bitwise the
    Simulation that would run it alone.

    control: "gait" (the law (21), its fields written each step of the environment), "setpoint"
    or "torque" (ctrl, held over each step)."""

    def __init__(self, model, n, control, gait):
        self.model, self.n, self.control = model, n, control
        self._gait = gait  # the base gait (law (21), no ramp): reset puts it in force
        self.batch = Batch(model, n, gait, threads=1, control=control)
        self.is3d = bool(model.is_3d)
        self.nq, self.njnt, self.nmotor = model.nq, model.njnt, model.nmotor
        self._sim0 = None

    def reset(self, i, pose, r, rdot):
        """Robot i back to rest with the base gait (lh_data_reset), then the given head pose
        and joint angles and rates."""
        b = self.batch
        b.reset([i], gait=self._gait)
        b.pose[i] = pose
        b.r[i] = r
        b.rdot[i] = rdot

    def set_gaits(self, idx, freq, amp, waves, turn, pitch_offset=None):
        """The gait fields (Hz, rad, 1, 1, rad; arrays over idx) of robots idx, in force from
        their next step. The values are within bounds that SwimEnv checked once with
        lh_gait_check and lh_run_check (the batch checks a changed gait again)."""
        g = self.batch._gaits
        g["freq"][idx], g["amp"][idx], g["waves"][idx], g["turn"][idx] = freq, amp, waves, turn
        if self.is3d and pitch_offset is not None:
            g["pitch_offset"][idx] = pitch_offset

    def set_ctrls(self, idx, values):
        """The ctrl of robots idx (set points, rad, or torques, N m; (len(idx), nmotor)), held
        over each step."""
        (self.batch._tau if self.control == "torque" else self.batch._ctrl)[idx] = values

    def time(self):
        """Each robot's time, s (n,)."""
        return self.batch._time.copy()

    def set_times(self, idx, t):
        """The time (the gait law's clock) of robots idx."""
        self.batch._time[idx] = t

    def step(self, dt, k, active):
        """k RK4 steps of dt for each robot of active (indices): returns {i: message} of the robots
        that diverged (their state is the last good one; the others have gone on)."""
        b = self.batch
        mask = np.zeros(self.n, dtype=bool)
        mask[active] = True
        before = b._status == 0
        b.step(dt, k, mask=mask)
        bad = np.flatnonzero(mask & before & (b._status != 0))
        return {int(i): b.message(int(i)) for i in bad}

    def state(self):
        """(pose, twist, r, rdot) copies, shapes (n, 3|7), (n, 3|6), (n, njnt), (n, njnt)."""
        b = self.batch
        return b.pose.copy(), b.twist.copy(), b.r.copy(), b.rdot.copy()

    def power(self):
        """Each robot's motor power now (the sum of max(Gamma_j rdot_j, 0), W; lh_observe's
        p_motor_positive); NaN where the library refuses the state."""
        return self.batch._observed("p_motor_positive")

    def midline3d(self, i):
        """Robot i's midline, (x, y, z) m (z = 0 for a planar model)."""
        return self.batch.midline3d(i)

    def simulation(self, i):
        """A Simulation on robot i's data, for reading (Batch._simulation)."""
        return self.batch._simulation(i)
