"""acnoise: RL control policies with autocorrelated (moving-average) exploration noise.

Implements P. Wawrzyński, "Control Policy with Autocorrelated Noise in Reinforcement
Learning for Robotics" (IJMLC 2015): a_t = g(s_t; θ) + ξ_t, ξ a moving average of M
Gaussians, with the rules that keep exploration equal when the control step δ changes.
"""

import os

# torch's CPU matmuls are Intel MKL's, which on some CPUs picks its code path call by call
# (an AMD EPYC: agent k of a batch differed from agent k alone in the 9th digit). Its
# Conditional Numerical Reproducibility mode, set before torch loads MKL, keeps one path per
# CPU, so each seed's numbers do not depend on the seeds batched with it. A user's own
# MKL_CBWR stands; torch imported before acnoise leaves MKL as it was.
os.environ.setdefault("MKL_CBWR", "AUTO")

__version__ = "0.1.0"

CARTPOLE_ENV_ID = "acnoise/CartPoleSwingUp-v0"


def register_envs() -> None:
    """Register acnoise's gymnasium envs (idempotent). Importing the package does it, which is
    what gymnasium's `gym.make("acnoise_cli:acnoise/CartPoleSwingUp-v0")` relies on."""
    import gymnasium as gym

    if CARTPOLE_ENV_ID not in gym.registry:
        gym.register(id=CARTPOLE_ENV_ID,
                     entry_point="acnoise_cli.envs.cartpole:CartPoleSwingUpEnv")


register_envs()
