"""`algo.density=conditional`: the agent's view of a noise process that has a finite state.

The paper's ACER takes the density of a_t to be N(g(s_t), σ²I) whatever the noise (Sec.
III-B). For a moving average ξ_t = ζ_t + ζ_{t−1} + … + ζ_{t−M+1}, only ζ_t is drawn at
step t: the rest was drawn before, and already moved the robot into s_t. So s_t carries
part of ξ_t, and a critic V(s_t) errs in ways correlated with it.

With this option the agent sees the process as part of the environment:
- inputs: s_t plus the process's state (its M − 1 past ζ, ÷ their std). Only the critic
  reads them; the actor's weights from them stay 0, so the policy is still g(s) + ξ, as
  smooth as before.
- its own action: a_t less what the state predicts of ξ_t, i.e. g(s_t) + ζ_t. Its density,
  N(g(s_t), σ²/M · I), is exact given the state, and the score (ζ_t ÷ its variance) is
  independent of s_t.

The learner gets the state's law of motion (`noise.StateFilter`): with it ACER takes the
law of a window's actions given the state before it, and both learners add the pathwise
term of the next state's dependence on g (docs/conditional.md). White noise has no state:
the option then changes nothing, bit for bit.
"""

from __future__ import annotations

import numpy as np

from acnoise_cli.core.errors import UserError
from acnoise_cli.core.noise import NoiseProcess


class NoiseConditioning:
    """Inputs and own actions of an agent that conditions on `noise`'s state."""

    def __init__(self, noise: NoiseProcess):
        try:
            self.extra_inputs = noise.state_size
        except ValueError as err:  # the message names the kinds that have a state
            raise UserError(f"algo.density=conditional: {err}") from None
        self.noise = noise

    def agent_options(self) -> dict:
        """The agent's constructor options this view needs."""
        return {"critic_only_inputs": self.extra_inputs, "density_sigma": self.noise.fresh_std(),
                "noise_filter": self.noise.state_filter()}

    def inputs(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(obs with the noise's state appended, E[next ξ | state]); before a sample these
        are the agent's inputs and what to subtract from its action, after it the next
        inputs."""
        features, predicted = self.noise.state()
        return np.concatenate([obs, features], axis=1), predicted


class Unconditioned:
    """The paper's view: inputs are the observations, the agent's action is the action."""

    extra_inputs = 0

    def agent_options(self) -> dict:
        return {}

    def inputs(self, obs: np.ndarray) -> tuple[np.ndarray, float]:
        return obs, 0.0
