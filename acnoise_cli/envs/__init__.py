"""Task registry: task name -> a factory of batched environments (one env per agent).

A batched environment has n_envs, obs_dim, action_dim, dt, max_steps, action_limit (the
range the policy mean must stay in), force_limit (actuator maxima, for load metrics),
reset(mask) -> obs and step(actions) -> (obs, reward, terminated, truncated), all arrays
over envs; after each step, applied_force holds what the actuators delivered (for the load
metrics). It scales every non-terminal reward by the reward factor it is given (eq. 30).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from acnoise_cli.core.errors import UserError
from acnoise_cli.core.specs import TaskSpec
from acnoise_cli.core.timescale import Setup

BatchFactory = Callable[[TaskSpec, Setup, list[np.random.Generator]], object]


def _cartpole(task: TaskSpec, setup: Setup, rngs: list[np.random.Generator]):
    from acnoise_cli.envs.cartpole import CartPoleSwingUpBatch

    return CartPoleSwingUpBatch(len(rngs), setup.dt, physics_dt=task.physics_dt,
                                duration=task.duration, reward_factor=setup.reward_factor,
                                terminal_penalty=task.terminal_penalty, rngs=rngs)


def _half_cheetah(task: TaskSpec, setup: Setup, rngs: list[np.random.Generator]):
    from acnoise_cli.envs.mujoco.gym import GymBatch

    return GymBatch("HalfCheetah-v5", setup.dt, rngs, duration=task.duration,
                    reward_factor=setup.reward_factor)


def _any_gym(task: TaskSpec, setup: Setup, rngs: list[np.random.Generator]):
    from acnoise_cli.envs.mujoco.gym import GymBatch

    if not task.env_id:
        raise UserError("task=gym needs task.env_id, a gymnasium MuJoCo env such as Hopper-v5")
    return GymBatch(str(task.env_id), setup.dt, rngs, duration=task.duration,
                    reward_factor=setup.reward_factor)


def _any_dm_control(task: TaskSpec, setup: Setup, rngs: list[np.random.Generator]):
    if not task.domain or not task.suite_task:
        raise UserError("task=dmc needs task.domain and task.task, e.g. task.domain=walker "
                        "task.task=run")
    from dm_control import suite

    if (task.domain, task.suite_task) not in suite.ALL_TASKS:
        raise UserError(f"task.domain={task.domain} task.task={task.suite_task} is not a "
                        "dm_control suite task; e.g. walker run, cheetah run, hopper hop")
    return _dm_control(str(task.domain), str(task.suite_task))(task, setup, rngs)


def _servo_walker(task: TaskSpec, setup: Setup, rngs: list[np.random.Generator]):
    from acnoise_cli.envs.mujoco.servo import ServoWalkerBatch

    return ServoWalkerBatch(task.robot, setup.dt, rngs, duration=task.duration,
                            reward_factor=setup.reward_factor, alive_bonus=task.alive_bonus,
                            fall_penalty=task.fall_penalty, gait=task.gait)


def _dm_control(domain: str, task_name: str) -> BatchFactory:
    def factory(task: TaskSpec, setup: Setup, rngs: list[np.random.Generator]):
        from acnoise_cli.envs.mujoco.dmc import DMCBatch

        return DMCBatch(domain, task_name, setup.dt, rngs, duration=task.duration,
                        reward_factor=setup.reward_factor)

    return factory


TASKS: dict[str, BatchFactory] = {
    "cartpole": _cartpole,
    "half_cheetah": _half_cheetah,
    "walker": _servo_walker,
    "humanoid": _servo_walker,
    "bioloid": _servo_walker,
    "dmc_cartpole_swingup": _dm_control("cartpole", "swingup"),
    "dmc_cheetah_run": _dm_control("cheetah", "run"),
    "gym": _any_gym,
    "dmc": _any_dm_control,
}


def make_batch_env(task: TaskSpec, setup: Setup, rngs: list[np.random.Generator]):
    """The task's batched environment at the setup's dt; bad settings raise UserError."""
    if task.name not in TASKS:
        raise UserError(f"task={task.name} has no environment yet; "
                        f"trainable tasks: {', '.join(TASKS)}")
    try:
        return TASKS[task.name](task, setup, rngs)
    except ValueError as err:
        raise UserError(f"task={task.name}: {err}") from None
