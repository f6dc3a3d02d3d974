"""acnoise: RL control policies with autocorrelated (moving-average) exploration noise.

Implements P. Wawrzyński, "Control Policy with Autocorrelated Noise in Reinforcement
Learning for Robotics" (IJMLC 2015): a_t = g(s_t; θ) + ξ_t, ξ a moving average of M
Gaussians, with the rules that keep exploration equal when the control step δ changes.
"""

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
