"""Per-agent accumulators of the episodes in progress: return, length, actions, forces.

Logging a step is one compiled call (numba): with ~10 agents, the numpy version's fancy
indexing cost more than the env step itself.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from acnoise_cli.core.metrics import actuator_load, episode_metrics, servo_temperature


@njit(cache=True)
def _record(actions, forces, ret, length, env_steps, action, force, reward) -> None:
    max_steps = actions.shape[1]
    for k in range(actions.shape[0]):
        # A diverged agent goes on stepping with nothing popped: it wraps around, unlogged.
        slot = length[k] % max_steps
        actions[k, slot] = action[k]
        forces[k, slot] = force[k]
        ret[k] += reward[k]
        length[k] += 1
        env_steps[k] += 1


def walked(env, k: int) -> tuple[float, float]:
    """Env k's forward displacement [m] and spin cost since its reset, each 0 for an env
    that does not report it (spin: all but the servo walkers)."""
    distance = env.distance(k) if hasattr(env, "distance") else 0.0
    return distance, env.spin_cost(k) if hasattr(env, "spin_cost") else 0.0


@dataclass
class EpisodeStats:
    """Per-agent accumulators of the episode in progress, with its actions for the metrics."""

    n: int
    action_dim: int
    max_steps: int
    force_limit: float | np.ndarray
    ret: np.ndarray = field(init=False)
    length: np.ndarray = field(init=False)
    actions: np.ndarray = field(init=False)
    finished: np.ndarray = field(init=False)
    env_steps: np.ndarray = field(init=False)

    def __post_init__(self):
        self.ret = np.zeros(self.n)
        self.length, self.env_steps = np.zeros(self.n, int), np.zeros(self.n, int)
        self.finished = np.zeros(self.n, int)
        self.actions = np.zeros((self.n, self.max_steps, self.action_dim))
        self.forces = np.zeros((self.n, self.max_steps, self.action_dim))

    def add(self, action: np.ndarray, force: np.ndarray, reward: np.ndarray) -> None:
        """Log one step of every agent: its action, delivered force and reward."""
        _record(self.actions, self.forces, self.ret, self.length, self.env_steps,
                np.ascontiguousarray(action, dtype=np.float64),
                np.ascontiguousarray(force, dtype=np.float64).reshape(self.n, self.action_dim),
                np.ascontiguousarray(reward, dtype=np.float64))

    def pop(self, k: int, terminated: bool, dt: float, distance: float = 0.0,
            spin: float = 0.0) -> dict:
        """Agent k's finished episode as a log row, and a clean slate for its next one.

        distance: how far the body moved forward in the episode [m], logged as its mean
        forward speed; spin: what spinning cost its return (each 0 where the env does not
        report it)."""
        self.finished[k] += 1
        length = min(int(self.length[k]), self.max_steps)
        row = {"episode": int(self.finished[k]), "env_steps": int(self.env_steps[k]),
               "sim_time_s": float(self.env_steps[k] * dt), "return": float(self.ret[k]),
               "length": length, "terminated": bool(terminated),
               "forward_speed": distance / (length * dt) if length else 0.0,
               "spin_cost": float(spin),
               **episode_metrics(self.actions[k, :length], dt),
               **actuator_load(self.forces[k, :length], self.force_limit),
               **servo_temperature(self.forces[k, :length], self.force_limit, dt)}
        self.ret[k] = 0.0
        self.length[k] = 0
        return row
