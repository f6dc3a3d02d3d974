"""Shared test helpers: run the CLI in-process and capture exit code, stdout, stderr."""

import os
import sys

import pytest

os.environ.setdefault("MUJOCO_GL", "disable")  # nothing renders; no display needed

# absl (dm_control's logging) binds its handler to the sys.stderr of the moment it is first
# imported: under pytest, a capture stream. When Hydra reconfigures logging (train runs
# in-process), logging.shutdown closes that handler, and absl's close() closes any stream
# that is not the current sys.stderr — pytest's capture — which kills the session. Bound to
# the real stderr, it is never closed.
import absl.logging  # noqa: E402

from acnoise_cli.config.specs import resolve

absl.logging.get_absl_handler().python_handler.stream = sys.__stderr__

if os.environ.get("PYTEST_XDIST_WORKER"):
    # One xdist worker per core, as `reproduce` runs one worker per core; torch's default
    # of a thread per core in every worker oversubscribes the cores, and the slow tier's
    # in-process `train` runs crawled (docs/results.md). Imported after acnoise_cli, which
    # sets MKL's reproducible mode before torch loads MKL.
    import torch

    torch.set_num_threads(1)


@pytest.fixture
def cli(capsys):
    """cli(*args) -> (exit_code, stdout, stderr) of `acnoise args...`, run in this process."""
    from acnoise_cli.cli import main

    def invoke(*args: str) -> tuple[int, str, str]:
        try:
            main(list(args))
            code = 0
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        out, err = capsys.readouterr()
        return code, out, err

    return invoke



@pytest.fixture
def cli_process():
    """cli_process(*args) -> (exit_code, stdout, stderr) of `acnoise args...` in a new process.

    For Hydra multirun: it reconfigures logging process-wide, which does not mix with other
    libraries' handlers bound to earlier tests' (closed) captured streams.
    """
    import subprocess
    import sys

    def invoke(*args: str) -> tuple[int, str, str]:
        proc = subprocess.run([sys.executable, "-m", "acnoise_cli.cli", *args],
                              capture_output=True, text=True, timeout=600)
        return proc.returncode, proc.stdout, proc.stderr

    return invoke


@pytest.fixture
def assert_resume_is_bit_identical(tmp_path):
    """(overrides, steps) -> checks that resuming a checkpoint taken after `steps` batch steps
    continues exactly as the uninterrupted run: same episode returns and log rows, same final
    weights."""
    import numpy as np

    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.store import snapshot
    from acnoise_cli.train.trainer import BatchTrainer

    def check(overrides: list[str], steps: int) -> None:
        cfg = compose_config(overrides)
        spec = resolve(cfg)
        whole = BatchTrainer(spec, [0, 1], episodes=3)
        for _ in range(steps):
            whole.step()
        snapshot.save(tmp_path / "ckpt.npz", whole.checkpointed(), {"seeds": [0, 1]})
        resumed = BatchTrainer(spec, [0, 1], episodes=3)
        snapshot.restore(resumed.checkpointed(), *snapshot.load(tmp_path / "ckpt.npz")[:2])
        rows = {"whole": [], "resumed": []}  # every logged column, not only the returns
        while whole.running:
            whole.step(lambda k, row: rows["whole"].append((k, row)))
            resumed.step(lambda k, row: rows["resumed"].append((k, row)))
        assert whole.loop.returns == resumed.loop.returns
        assert rows["whole"] == rows["resumed"] and rows["whole"]
        np.testing.assert_array_equal(whole.agent.nets.flat(), resumed.agent.nets.flat())

    return check
