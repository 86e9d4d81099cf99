"""Observation and action spaces: gymnasium's Box when gymnasium is importable, otherwise a
small Box with the same attributes and methods that the MARL libraries read."""

import numpy as np


class _Box:
    """A box in R^n: low, high, shape, dtype, sample(), contains() and seed()."""

    def __init__(self, low, high, shape, dtype=np.float32):
        self.dtype = np.dtype(dtype)
        self.shape = tuple(shape)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        low = np.where(np.isfinite(self.low), self.low, -1e3)
        high = np.where(np.isfinite(self.high), self.high, 1e3)
        return self._rng.uniform(low, high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def Box(low, high, shape, dtype=np.float32):  # noqa: N802 (named like the class it makes)
    try:
        import gymnasium
    except ImportError:
        return _Box(low, high, shape, dtype)
    return gymnasium.spaces.Box(low=low, high=high, shape=tuple(shape), dtype=dtype)
