# SPDX-License-Identifier: MIT
"""lighthill.envs (docs/envs.md): Gymnasium's API with and without Gymnasium, the tasks, the
action modes, determinism by seed, bad input, divergence, the vector environment's autoreset."""
import inspect
import json
import os
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lighthill as lh
from lighthill import envs
from lighthill.envs import SwimEnv, VectorSwimEnv

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
FAST = dict(frame_skip=10, episode_steps=6)


def same(a, b):
    """Gymnasium's data_equivalence(exact=True): the same types, keys, shapes, dtypes and
    values to the bit."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b)
    return a == b


@pytest.mark.parametrize("task", envs.TASKS)
@pytest.mark.parametrize("action", envs.ACTIONS)
def test_api(task, action):
    """reset and step return Gymnasium's tuples; observations in the space, of its dtype and
    shape; rewards floats; flags bools; infos dicts."""
    env = SwimEnv(task, action=action, **FAST)
    sig = inspect.signature(env.reset)
    assert sig.parameters["seed"].default is None and "options" in sig.parameters
    assert env.metadata["render_modes"] == ["rgb_array"] and env.metadata["render_fps"] == 200.0
    assert env.observation_space.dtype == np.float64 and env.action_space.dtype == np.float32
    assert env.observation_space.shape == (len(env.observation_names),)
    assert env.action_space.shape == (len(env.action_names),) == (len(env.action_units),)
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    r = env.reset(seed=3)
    assert isinstance(r, tuple) and len(r) == 2
    obs, info = r
    assert isinstance(info, dict) and obs.dtype == np.float64 and obs in env.observation_space
    env.action_space.seed(5)
    for k in range(FAST["episode_steps"]):
        r = env.step(env.action_space.sample())
        assert isinstance(r, tuple) and len(r) == 5
        obs, rew, term, trunc, info = r
        assert obs.dtype == np.float64 and obs.shape == env.observation_space.shape
        assert obs in env.observation_space
        assert type(rew) is float and np.isfinite(rew)
        assert type(term) is bool and type(trunc) is bool and isinstance(info, dict)
        assert rew == pytest.approx(sum(info["reward_terms"].values()), rel=1e-12, abs=1e-12)
        assert set(info["reward_terms"]) == set(env.reward_weights)
        assert not term, info["reason"]
    assert trunc and info["reason"] == "time_limit"
    assert info["t_s"] == pytest.approx(FAST["episode_steps"] * env.control_dt)
    env.close()
    env.close()  # twice is allowed


def test_check_env_seeding():
    """What gymnasium.utils.env_checker.check_env checks of seeding: reset(seed=123) twice
    gives the same observation and generator state, reset() without a seed goes on with the
    generator, another seed another state; a step after the same seeded reset is the same
    (observation, reward, flags and info, to the bit), and so is the generator after it."""
    env = SwimEnv("goto", **FAST)
    o1, _ = env.reset(seed=123)
    st1 = env.unwrapped._np_random.bit_generator.state
    o2, _ = env.reset()
    o3, _ = env.reset(seed=123)
    st3 = env.unwrapped._np_random.bit_generator.state
    o4, _ = env.reset()
    assert same(o1, o3) and same(o2, o4) and not same(o1, o2) and st1 == st3
    env.reset(seed=456)
    assert env.unwrapped._np_random.bit_generator.state != st1
    env.action_space.seed(123)
    a = env.action_space.sample()
    env.reset(seed=123)
    s0 = env.step(a)
    rng0 = env.np_random.bit_generator.state
    env.reset(seed=123)
    s1 = env.step(a)
    assert env.np_random.bit_generator.state == rng0
    assert same(s0, s1) and s0[3] is False
    env.reset(options={})


@pytest.mark.parametrize("task,action", [("goto", "gait"), ("path", "torque"),
                                         ("depth", "setpoints"), ("cruise", "setpoints")])
def test_deterministic_by_seed(task, action):
    """Two environments with the same seed give bitwise the same trajectory of observations
    and rewards; another seed another one."""
    def run(seed):
        env = SwimEnv(task, action=action, frame_skip=10, episode_steps=25)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(11)
        out = [obs]
        for _ in range(25):
            o, r, term, trunc, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
            out += [o, np.array([r, term, trunc])]
            if term or trunc:
                break
        return np.concatenate([np.ravel(x) for x in out])

    a, b, c = run(42), run(42), run(43)
    assert a.tobytes() == b.tobytes()
    assert a.shape != c.shape or not np.array_equal(a, c)


def test_bad_input(model, tmp_path):
    env = SwimEnv("cruise", **FAST)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(4))
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"NaN"):
        env.step([0.0, float("nan"), 0.0, 0.0])
    with pytest.raises(ValueError, match=r"NaN"):
        env.step([0.0, 0.0, float("inf"), 0.0])
    with pytest.raises(ValueError, match=r"expected shape \(4,\) \(freq, amp_deg, waves, turn\)"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"expected shape \(4,\)"):
        env.step(np.zeros((1, 4)))
    with pytest.raises(ValueError, match=r"expected shape \(4,\)"):
        env.step(0.5)
    with pytest.raises(TypeError, match="dtype"):
        env.step(["a", "b", "c", "d"])
    with pytest.raises(TypeError, match="dtype"):
        env.step(np.zeros(4, dtype=complex))
    with pytest.raises(TypeError):
        env.step(None)
    # outside the space: clipped, and said so
    _, _, _, _, info = env.step([5.0, -7.0, 0.5, 0.0])
    assert info["action_clipped"] is True
    assert list(info["action_applied"]) == [1.0, -1.0, 0.5, 0.0]
    _, _, _, _, info = env.step([1.0, -1.0, 0.5, 0.0])
    assert info["action_clipped"] is False
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=1.5)
    with pytest.raises(ValueError, match="options: 'target' is not a reset option"):
        env.reset(options={"target": (1, 2)})
    with pytest.raises(TypeError, match="options"):
        env.reset(options=[1])
    env.close()
    for f in (lambda: env.step(np.zeros(4)), lambda: env.reset(), env.render):
        with pytest.raises(RuntimeError, match="closed"):
            f()
    # the end of an episode
    env = SwimEnv("cruise", frame_skip=5, episode_steps=1)
    env.reset(seed=0)
    assert env.step(np.zeros(4))[3]
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step(np.zeros(4))
    # constructor arguments
    for kw, err, pat in [(dict(task="swim"), ValueError, "task: 'swim' is not one of"),
                         (dict(action="force"), ValueError, "action: 'force'"),
                         (dict(frame_skip=0), ValueError, "frame_skip"),
                         (dict(frame_skip=2.5), TypeError, "frame_skip"),
                         (dict(dt=-1e-3), ValueError, "dt"),
                         (dict(dt=float("nan")), ValueError, "dt"),
                         (dict(dt=1e-2), ValueError, "dt"),  # beyond the stable step
                         (dict(dt=1e-2, action="torque"), ValueError, "dt"),
                         (dict(episode_steps=0), ValueError, "episode_steps"),
                         (dict(reward_weights={"speeed": 1}), ValueError, "speeed.*speed"),
                         (dict(reward_weights={"speed": float("nan")}), ValueError, "speed"),
                         (dict(gait_bounds={"freq": (0.5, 150.0)}), ValueError, "freq"),
                         (dict(gait_bounds={"freq": (0.0, 1.0)}), ValueError, "freq"),
                         (dict(gait_bounds={"pitch_offset_deg": (0, 1)}), ValueError,
                          "pitch_offset_deg"),
                         (dict(task="depth", model=model), ValueError, "3-D model"),
                         (dict(model="amphibot3"), TypeError, "model"),
                         (dict(render_mode="human"), ValueError, "render_mode"),
                         (dict(render_size=(4, 4)), ValueError, "render_size"),
                         (dict(task="goto", target=(1.0, float("nan"))), ValueError, "target"),
                         (dict(task="path", path=[[0, 0]]), ValueError, "path"),
                         (dict(task="path", path=[[0, 0], [0, 0]]), ValueError, "length 0"),
                         (dict(heading="north"), TypeError, "heading"),
                         (dict(nonsense=1), TypeError, "nonsense")]:
        with pytest.raises(err, match=pat):
            SwimEnv(**kw)
    e3 = lh.Model.load(os.path.join(ROOT, "models", "eel3d.json"))
    with pytest.raises(ValueError, match="3-D"):
        SwimEnv("goto", model=e3)


def test_diverged_ends_the_episode(stiff_fluid_model):
    """A simulation that diverges ends the episode (terminated, info says why) instead of
    raising; the observation is the last good state's, finite."""
    env = SwimEnv("cruise", model=stiff_fluid_model, dt=5e-3, frame_skip=20, episode_steps=50)
    obs, _ = env.reset(seed=0)
    for k in range(50):
        obs, rew, term, trunc, info = env.step(np.ones(4))
        if term:
            break
    assert term and not trunc and info["diverged"] is True
    assert info["reason"].startswith("diverged: ") and "diverged" in info["reason"][10:]
    assert np.all(np.isfinite(obs)) and np.isfinite(rew) and obs in env.observation_space
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step(np.ones(4))
    env.reset(seed=0)  # a new episode from rest
    v = VectorSwimEnv(2, "cruise", model=stiff_fluid_model, dt=5e-3, frame_skip=20,
                      episode_steps=50)
    v.reset(seed=0)
    for k in range(50):
        _, _, term, _, infos = v.step(np.ones((2, 4)))
        if term.any():
            break
    assert term.all() and infos["diverged"].all()


def test_gait_frequency_changes_keep_the_phase():
    """A new frequency each step does not jump the wave: the law (21) runs on a clock set so
    that the phase goes on (the motors' set points move at most A 2 pi nu dt a step), and the
    observed phase advances by nu control_dt."""
    env = SwimEnv("cruise", frame_skip=1, episode_steps=400, heading=0.0)
    env.reset(seed=0)
    sim = env.simulation
    lo, hi = env.action_bounds
    rd, ph = [], []
    names = env.observation_names
    i_s, i_c = names.index("phase_sin"), names.index("phase_cos")
    for k in range(400):
        a = np.array([1.0 if k % 2 else -1.0, 1.0, 0.0, 0.0])  # 2 Hz and 0.3 Hz in turn
        obs = env.step(a)[0]
        sim.forward()
        rd.append(sim.rd.copy())
        ph.append(np.arctan2(obs[i_s], obs[i_c]) / (2 * np.pi))
    jump = np.max(np.abs(np.diff(np.array(rd), axis=0)))
    amax = np.radians(hi[1])
    assert jump <= amax * 2 * np.pi * hi[0] * env.sim_dt * 1.01, jump
    f = np.where(np.arange(400) % 2, hi[0], lo[0])
    dph = (np.diff(ph) - f[1:] * env.control_dt + 0.5) % 1.0 - 0.5
    assert np.max(np.abs(dph)) < 1e-9


def test_tasks_do_what_they_say():
    """A fixed gait swims along +x from the start: cruise along 0 rewards the speed, goto a
    point ahead is reached, path a straight line is finished, depth with a pitch offset dives."""
    mid = np.zeros(4)  # the middle of the gait bounds: 1.15 Hz, 20 deg, 0.875 waves, no turn
    env = SwimEnv("cruise", heading=0.0, episode_steps=100)
    env.reset(seed=1)
    for _ in range(100):
        _, rew, term, trunc, info = env.step(mid)
    assert info["x"] > 0.5 and info["speed_along_mps"] > 0.2 and info["reward_terms"]["speed"] > 0
    env = SwimEnv("goto", target=(1.0, 0.0), episode_steps=300)
    env.reset(seed=1)
    for k in range(300):
        _, rew, term, trunc, info = env.step(mid)
        if term or trunc:
            break
    assert term and info["reason"] == "reached" and info["is_success"] is True
    assert info["distance_m"] < 0.2 and info["reward_terms"]["reach"] == 10.0
    env = SwimEnv("path", path=[[0, 0], [0.6, 0], [1.2, 0.0]], episode_steps=300)
    env.reset(seed=1)
    for k in range(300):
        _, rew, term, trunc, info = env.step(mid)
        if term or trunc:
            break
    assert term and info["reason"] == "finished" and info["progress_m"] > 1.0
    env = SwimEnv("depth", depth=0.5, episode_steps=100)
    obs, info = env.reset(seed=1)
    assert info["depth_m"] == 0.0 and info["depth_error_m"] == -0.5
    for _ in range(100):
        obs, rew, term, trunc, info = env.step(np.array([0, 0.5, 0, 0, 1.0]))  # +3 deg
    assert info["depth_m"] > 0.05 and obs[env.observation_names.index("depth_m")] > 0.05
    hp = env.simulation.head_pose()  # the info's angles are lh_head_pose's (Z-Y-X)
    assert info["z"] == hp.pos[2] and abs(info["pitch"]) > 1e-3
    for k in ("yaw", "pitch", "roll"):
        assert info[k] == pytest.approx(hp[k], abs=1e-12)
    names = env.observation_names
    assert obs[names.index("pitch_rad")] == info["pitch"]
    assert obs[names.index("heading_cos")] == pytest.approx(np.cos(hp.yaw + np.pi), abs=1e-12)


def test_options_and_task_observations():
    env = SwimEnv("goto", target=(2.0, 0.0), **FAST)
    obs, info = env.reset(seed=0, options={"target": (0.0, 3.0)})
    n = env.observation_names
    # the robot swims along +x from the origin: a target at (0, 3) is 3 m to its left
    assert obs[n.index("target_forward_m")] == pytest.approx(0.0, abs=1e-12)
    assert obs[n.index("target_left_m")] == pytest.approx(3.0)
    assert list(info["target"]) == [0.0, 3.0] and info["heading"] == 0.0
    obs, info = env.reset(seed=0)
    assert list(info["target"]) == [2.0, 0.0]
    env = SwimEnv("cruise", heading=np.pi / 2, **FAST)
    obs, info = env.reset(seed=0)
    assert obs[env.observation_names.index("heading_error_sin")] == pytest.approx(1.0)
    env = SwimEnv("path", **FAST)
    obs, info = env.reset(seed=0, options={"path": [[0, 0], [1, 0], [1, 1], [2, 1]]})
    assert info["path_length_m"] == 3.0 and info["progress_m"] == 0.0
    assert obs[env.observation_names.index("path_remaining_m")] == 3.0
    obs, info = env.reset(seed=0)  # a random path of 4 segments of 1 m
    assert info["path_length_m"] == pytest.approx(4.0)
    env = SwimEnv("depth", **FAST)
    _, info = env.reset(seed=0)
    assert 0.3 <= info["target_depth_m"] <= 1.0
    _, info = env.reset(seed=0, options={"depth": 0.7})
    assert info["target_depth_m"] == 0.7 and info["depth_error_m"] == -0.7


def test_physical_actions_and_modes(model):
    env = SwimEnv("cruise", action="torque", normalize=False, **FAST)
    assert np.allclose(env.action_space.high, model.torque_limit) and env.action_units[0] == "N m"
    env.reset(seed=0)
    env.step(np.full(7, 0.1))
    assert np.all(env.simulation.ctrl == 0.1) and env.simulation.control == "torque"
    env = SwimEnv("cruise", action="setpoints", setpoint_limit=0.4, **FAST)
    env.reset(seed=0)
    env.step(np.full(7, 0.5))  # normalised: half way from -0.4 to 0.4
    assert np.allclose(env.simulation.ctrl, 0.2) and env.simulation.control == "setpoint"
    env = SwimEnv("cruise", gait_bounds={"freq": (0.5, 1.5)}, normalize=False, **FAST)
    assert list(env.action_space.low) == [0.5, 0.0, 0.25, -0.5]
    env.reset(seed=0)
    env.step([1.5, 30.0, 1.0, 0.1])
    g = env.simulation.gait
    assert (g.freq, g.waves, g.turn, g.ramp) == (1.5, 1.0, 0.1, 0.0)
    assert g.amp == pytest.approx(np.radians(30.0))


def test_vector_env_autoreset():
    """Batched arrays; Gymnasium's next-step autoreset: the step after a robot's last returns
    its new episode's first observation, reward 0, flags False, and ignores its action;
    robot i of a vector seeded s is the single environment seeded s + i."""
    n, steps = 3, 4
    v = VectorSwimEnv(n, "goto", frame_skip=10, episode_steps=steps)
    assert v.num_envs == n and v.metadata["autoreset_mode"] in ("next_step", envs._NEXT_STEP)
    assert v.observation_space.shape == (n,) + v.single_observation_space.shape
    assert v.action_space.shape == (n,) + v.single_action_space.shape
    obs, infos = v.reset(seed=10)
    assert obs.shape == v.observation_space.shape and obs in v.observation_space
    assert infos["distance_m"].shape == (n,) and infos["_distance_m"].all()
    singles = [SwimEnv("goto", frame_skip=10, episode_steps=steps) for _ in range(n)]
    first = [s.reset(seed=10 + i)[0] for i, s in enumerate(singles)]
    np.testing.assert_allclose(obs, np.array(first), rtol=1e-13, atol=1e-15)
    rng = np.random.default_rng(0)
    for k in range(steps):
        a = rng.uniform(-1, 1, (n, 4))
        obs, rew, term, trunc, infos = v.step(a)
        assert rew.dtype == np.float64 and term.dtype == bool and trunc.dtype == bool
        for i, s in enumerate(singles):
            o, r, te, tr, inf = s.step(a[i])
            np.testing.assert_allclose(obs[i], o, rtol=1e-13, atol=1e-15)
            assert rew[i] == pytest.approx(r, rel=1e-12, abs=1e-12)
            assert (term[i], trunc[i]) == (te, tr) and infos["reason"][i] == inf["reason"]
    assert trunc.all() and (infos["reason"] == "time_limit").all()
    last = obs.copy()
    obs, rew, term, trunc, infos = v.step(np.full((n, 4), 5.0))  # ignored: the resets
    assert not term.any() and not trunc.any() and np.all(rew == 0)
    assert not infos["_reward_terms"].any() and infos["_distance_m"].all()
    assert np.all(infos["t_s"] == 0) and not np.array_equal(obs, last)
    again = [s.reset()[0] for s in singles]  # each one's generator goes on
    np.testing.assert_allclose(obs, np.array(again), rtol=1e-13, atol=1e-15)
    obs, rew, term, trunc, infos = v.step(np.zeros((n, 4)))
    assert infos["_reward_terms"].all() and np.all(infos["t_s"] > 0)
    # a partial reset
    before = obs.copy()
    obs, infos = v.reset(options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(obs[0], before[0]) and not np.array_equal(obs[1], before[1])
    assert list(infos["_t_s"]) == [False, True, False]
    with pytest.raises(ValueError, match=r"expected shape \(3, 4\)"):
        v.step(np.zeros(4))
    with pytest.raises(ValueError, match="NaN"):
        v.step(np.full((n, 4), np.nan))
    with pytest.raises(ValueError, match="seeds"):
        v.reset(seed=[1, 2])
    frames = v.render()
    assert len(frames) == n and frames[0].shape == (480, 480, 3)
    v.close()
    v.close()
    with pytest.raises(RuntimeError, match="closed"):
        v.step(np.zeros((n, 4)))
    with pytest.raises(ValueError, match="num_envs"):
        VectorSwimEnv(0)


def test_render():
    for task, size in (("path", (320, 240)), ("depth", (200, 300))):
        env = SwimEnv(task, render_mode="rgb_array", render_size=size, **FAST)
        env.reset(seed=0)
        for _ in range(3):
            env.step(env.action_space.sample())
        f = env.render()
        assert isinstance(f, np.ndarray) and f.dtype == np.uint8 and f.shape == size[::-1] + (3,)
        assert len(np.unique(f.reshape(-1, 3), axis=0)) > 4  # drawn on: body, path, grid, text


def test_box_without_gymnasium():
    b = envs._Box(low=[-1, 0], high=[1, 2], dtype=np.float32, seed=3)
    assert b.shape == (2,) and b.dtype == np.float32 and b.low.dtype == np.float32
    xs = [b.sample() for _ in range(50)]
    assert all(x in b and x.dtype == np.float32 for x in xs)
    b.seed(3)
    assert np.array_equal(b.sample(), xs[0])
    assert [0.5, 1.0] in b and (0.5, 1.0) in b
    assert [1.5, 1.0] not in b and [0.5] not in b and [np.nan, 1.0] not in b
    assert np.zeros(2, dtype=np.float64) not in b  # float64 does not cast to float32 safely
    assert "a" not in b
    u = envs._Box(low=-np.inf, high=np.inf, shape=(3,), dtype=np.float64, seed=0)
    assert np.all(np.isfinite(u.sample())) and not u.is_bounded() and b.is_bounded()
    assert b == envs._Box(low=[-1, 0], high=[1, 2], dtype=np.float32) and b != u
    with pytest.raises(ValueError):
        envs._Box(low=1, high=0, shape=(1,))


def test_docs_name_every_term_and_observation():
    """docs/envs.md lists every reward term, observation entry, task option and id."""
    text = open(os.path.join(ROOT, "docs", "envs.md")).read()
    missing = []
    for task in envs.TASKS:
        for action in envs.ACTIONS:
            env = SwimEnv(task, action=action, **FAST)
            for name in env.observation_names + tuple(env.reward_weights):
                name = re.sub(r"^(r|rdot)\d+_", r"\1<j>_", name)
                name = re.sub(r"^last_motor\d+$", "last_motor<i>", name)
                if "`%s`" % name not in text:
                    missing.append(name)
    missing += [i for i in envs.ENV_IDS if "`%s`" % i not in text]
    assert not missing, "not in docs/envs.md: %s" % sorted(set(missing))


STUB = '''
import numpy as np
registry = {}
class _Spec:
    def __init__(self, **kw):
        self.__dict__.update(kw)
def register(id, entry_point=None, kwargs=None, nondeterministic=False,
             vector_entry_point=None, **rest):
    registry[id] = _Spec(id=id, entry_point=entry_point, kwargs=kwargs,
                         vector_entry_point=vector_entry_point)
class Env:
    metadata = {"render_modes": []}
    render_mode = None
    spec = None
    _np_random = None
    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random
    @property
    def unwrapped(self):
        return self
    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._np_random = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
from . import spaces, vector  # noqa: E402
'''
STUB_SPACES = '''
import numpy as np
class Box:
    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        self.low = np.asarray(low, dtype=self.dtype)
        self.high = np.asarray(high, dtype=self.dtype)
        self.shape = self.low.shape
        self._rng = np.random.default_rng(seed)
    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
    def sample(self):
        return self._rng.uniform(self.low, self.high).astype(self.dtype)
    def contains(self, x):
        x = np.asarray(x)
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))
    __contains__ = contains
'''
STUB_VECTOR = '''
import enum
from .. import Env
class AutoresetMode(enum.Enum):
    NEXT_STEP = "NextStep"
    SAME_STEP = "SameStep"
class VectorEnv(Env):
    pass
'''


def test_with_gymnasium_installed(tmp_path):
    """With a package named gymnasium importable, the environments derive from gymnasium.Env
    and gymnasium.vector.VectorEnv, use gymnasium.spaces.Box, say autoreset_mode NEXT_STEP and
    register their ids (a stand-in package of that interface: Gymnasium is not installed here)."""
    pkg = tmp_path / "gymnasium"
    (pkg / "vector").mkdir(parents=True)
    (pkg / "__init__.py").write_text(STUB)
    (pkg / "spaces.py").write_text(STUB_SPACES)
    (pkg / "vector" / "__init__.py").write_text(STUB_VECTOR)
    code = textwrap.dedent('''
        import json, numpy as np, gymnasium
        import lighthill
        from lighthill import envs
        e = lighthill.SwimEnv("goto", frame_skip=10, episode_steps=3)
        v = envs.VectorSwimEnv(2, "cruise", frame_skip=10, episode_steps=3)
        o, _ = e.reset(seed=1)
        r = e.step(e.action_space.sample())
        ov, _ = v.reset(seed=1)
        v.step(np.zeros((2, 4)))
        print(json.dumps(dict(
            have=envs.HAVE_GYMNASIUM, env=isinstance(e, gymnasium.Env),
            vec=isinstance(v, gymnasium.vector.VectorEnv),
            box=type(e.observation_space) is gymnasium.spaces.Box
                and type(v.action_space) is gymnasium.spaces.Box,
            autoreset=v.metadata["autoreset_mode"] is gymnasium.vector.AutoresetMode.NEXT_STEP,
            ids={k: [s.entry_point, s.kwargs, s.vector_entry_point]
                 for k, s in gymnasium.registry.items()},
            obs=o in e.observation_space and r[0] in e.observation_space,
            rng=type(e.np_random).__name__)))
    ''')
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(tmp_path), os.path.join(ROOT, "python")] +
        [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out.pop("ids") == {k: ["lighthill.envs:SwimEnv", kw, "lighthill.envs:VectorSwimEnv"]
                              for k, kw in envs.ENV_IDS.items()}
    assert out == dict(have=True, env=True, vec=True, box=True, autoreset=True, obs=True,
                       rng="Generator")


def test_make_by_id():
    e = envs.make("lighthill/EelDepth-v0", action="torque", **FAST)
    assert e.task == "depth" and e.action_mode == "torque" and e.model.is_3d
    v = envs.make_vec("lighthill/AmphiBotPath-v0", 2, **FAST)
    assert v.task == "path" and v.num_envs == 2
    with pytest.raises(ValueError, match="env_id"):
        envs.make("lighthill/Swimmer-v5")


def test_lazy_import():
    """import lighthill does not import lighthill.envs (nor Gymnasium); lighthill.SwimEnv
    does."""
    code = ("import sys, lighthill; a = 'lighthill.envs' in sys.modules; lighthill.SwimEnv; "
            "print(a, 'lighthill.envs' in sys.modules)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ), timeout=60)
    assert p.returncode == 0 and p.stdout.split() == ["False", "True"], p.stdout + p.stderr
    assert lh.SwimEnv is SwimEnv and lh.VectorSwimEnv is VectorSwimEnv


def test_velocities_are_the_positions_rates():
    """The observed earth-frame rates (the head frame's twist rotated by the head's attitude)
    are the derivatives of the observed positions: depth_rate_mps of depth_m (3-D, the
    quaternion's rotation), speed_along_mps of x (planar, heading 0), central differences."""
    for task, a, rate, pos, sign in (("depth", [0, 0.5, 0, 0, 1.0], "depth_rate_mps",
                                      "depth_m", 1.0),
                                     ("cruise", [0, 0.5, 0, 0], "speed_along_mps", "x", 1.0)):
        env = SwimEnv(task, frame_skip=1, episode_steps=2000, heading=0.0) if task == "cruise" \
            else SwimEnv(task, frame_skip=1, episode_steps=2000)
        env.reset(seed=0)
        names = env.observation_names
        v, p = [], []
        for k in range(1200):
            obs, _, _, _, info = env.step(a)
            v.append(obs[names.index(rate)])
            p.append(obs[names.index(pos)] if pos in names else info[pos])
        v, p = np.array(v), np.array(p)
        fd = (p[2:] - p[:-2]) / (2 * env.control_dt)
        scale = np.max(np.abs(v))
        err = np.abs(fd - sign * v[1:-1])[100:]  # after the start's jerk (no ramp)
        assert scale > 0.05 and np.max(err) < 2e-3 * scale, (task, np.max(err), scale)
