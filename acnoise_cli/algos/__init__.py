"""Algorithm registry: algo name -> class constructed as (obs_dim, action_dim, setup, rngs)."""

from __future__ import annotations

from acnoise_cli.algos.acer import BatchedACER
from acnoise_cli.algos.actor_critic import BatchedActorCritic
from acnoise_cli.core.errors import UserError

ALGOS = {"actor_critic": BatchedActorCritic, "acer": BatchedACER}


def make_agent(name: str, obs_dim: int, action_dim: int, setup, rngs, **options):
    """B agents of the named algorithm, one per generator in rngs."""
    if name not in ALGOS:
        raise UserError(f"algo={name} is unknown; valid: {', '.join(ALGOS)}")
    try:
        return ALGOS[name](obs_dim, action_dim, setup, rngs, **options)
    except (ValueError, TypeError) as err:  # TypeError: an option this algorithm lacks
        raise UserError(f"algo={name}: {err}") from None
