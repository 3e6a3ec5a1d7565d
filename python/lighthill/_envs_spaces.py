# SPDX-License-Identifier: MIT
"""The spaces of lighthill.envs (docs/envs.md): gymnasium.spaces.Box when Gymnasium is installed,
else _Box, a small Box of the same interface. Package-private: lighthill.envs re-exports Box."""
import numpy as np

try:  # optional: the environments work without it
    import gymnasium as _gym
except ImportError:  # pragma: no cover (depends on the machine)
    _gym = None


class _Box:
    """A box of R^n (Gymnasium's spaces.Box without Gymnasium): low, high (arrays of shape
    `shape` and type `dtype`), sample() (uniform within finite bounds; normal, or exponential
    beyond a finite bound, where a bound is infinite, as Gymnasium's), contains(x) (`x in box`:
    the shape, a dtype that casts to `dtype` safely, every entry within the bounds), seed(seed)
    for the generator of sample() (np.random.default_rng, Gymnasium's PCG64 from a
    SeedSequence)."""

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        self._shape = tuple(int(s) for s in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self._shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self._shape).copy()
        if np.any(self.low > self.high):
            raise ValueError("Box: a low bound exceeds its high bound")
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    shape = property(lambda s: s._shape, doc="the shape of an element (a tuple)")

    @property
    def np_random(self):
        """The generator of sample() (seeded by seed(); fresh entropy if never seeded)."""
        if self._np_random is None:
            self.seed(None)
        return self._np_random

    def seed(self, seed=None):
        """Seed sample()'s generator (np.random.default_rng(seed)); returns [seed]."""
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def is_bounded(self, manner="both"):
        """True when every bound is finite ("both"), every low ("below") or high ("above")."""
        below = bool(np.all(np.isfinite(self.low)))
        above = bool(np.all(np.isfinite(self.high)))
        return {"both": below and above, "below": below, "above": above}[manner]

    def sample(self):
        """A random element: uniform in a finite box; normal along an unbounded axis,
        low + exponential (high - exponential) along a half-bounded one (Gymnasium's rule)."""
        rng = self.np_random
        lo, hi = self.low.astype(np.float64), self.high.astype(np.float64)
        fl, fh = np.isfinite(lo), np.isfinite(hi)
        x = np.empty(self._shape)
        both, none = fl & fh, ~fl & ~fh
        x[both] = rng.uniform(lo[both], hi[both])
        x[none] = rng.normal(size=int(none.sum()))
        x[fl & ~fh] = lo[fl & ~fh] + rng.exponential(size=int((fl & ~fh).sum()))
        x[~fl & fh] = hi[~fl & fh] - rng.exponential(size=int((~fl & fh).sum()))
        return np.clip(x, self.low, self.high).astype(self.dtype)

    def contains(self, x):
        """x is an element: an array (or a sequence) of this shape, of a dtype that casts safely
        to this dtype, with every entry within [low, high] (so no NaN)."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (TypeError, ValueError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self._shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __eq__(self, other):
        return (isinstance(other, _Box) and self._shape == other._shape
                and self.dtype == other.dtype and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high))

    __hash__ = None

    def __repr__(self):
        return "Box(%s, %s, %s, %s)" % (np.min(self.low), np.max(self.high), self._shape,
                                        self.dtype)


Box = _gym.spaces.Box if _gym is not None else _Box


def _space(low, high, dtype):
    return Box(low=np.asarray(low, dtype=dtype), high=np.asarray(high, dtype=dtype), dtype=dtype)
