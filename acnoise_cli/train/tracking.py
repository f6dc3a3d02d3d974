"""Optional experiment tracking beside the CSV store (which stays the source of truth).

`logger=tensorboard` writes each seed's episodes as TensorBoard scalars under
`<seed dir>/tensorboard/`, tagged `episode/<column>` with the episode number as the step:
`tensorboard --logdir results/runs` shows every run and seed.
"""

from __future__ import annotations

from pathlib import Path

from acnoise_cli.core.errors import UserError

LOGGERS = ("none", "tensorboard")
_NOT_SCALARS = ("episode",)


def check_logger(name: object) -> str:
    """The logger's name if it is known and can run here, else a UserError."""
    if name not in LOGGERS:
        raise UserError(f"logger={name} is unknown; valid: {', '.join(LOGGERS)}")
    if name == "tensorboard":
        try:
            import tensorboard  # noqa: F401
        except ImportError:
            raise UserError("logger=tensorboard needs the tensorboard package: "
                            "pip install 'acnoise[tensorboard]'") from None
    return str(name)


class TensorboardEpisodes:
    """One seed's episode rows as scalars. A resumed run starts at its first episode not
    covered by the checkpoint (purge_step), so TensorBoard drops what the CSV dropped."""

    def __init__(self, seed_dir: Path, first_episode: int):
        from torch.utils.tensorboard import SummaryWriter

        self._writer = SummaryWriter(log_dir=str(Path(seed_dir) / "tensorboard"),
                                     purge_step=int(first_episode))

    def log(self, row: dict) -> None:
        for key, value in row.items():
            if key not in _NOT_SCALARS:
                self._writer.add_scalar(f"episode/{key}", float(value), int(row["episode"]))

    def close(self) -> None:
        self._writer.close()


def episode_tracker(name: str):
    """A factory (seed_dir, first_episode) -> tracker for the store, or None for no logger."""
    return TensorboardEpisodes if name == "tensorboard" else None
