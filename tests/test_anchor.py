"""Regression anchor: smoke runs whose returns must stay bit-identical on the pinned stack.

The anchor (tests/anchor.json) records the SHA-256 of each run's returns with the
constraints.txt it was recorded under, per CPU kind: torch's float results depend on the
kernels the CPU runs (the compiled actor-critic's do not, so far). A change of code that
moves any number, on the same pins and CPU kind, fails here; re-record deliberately, with a
commit that says why (it keeps the other CPU kinds' records):

    .venv/bin/python tests/test_anchor.py --record
"""

from __future__ import annotations

import hashlib
import json
import platform
import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from acnoise_cli.config.specs import resolve

ROOT = Path(__file__).resolve().parent.parent
ANCHOR = Path(__file__).with_name("anchor.json")
PINNED = ("numpy", "numba", "torch", "scipy", "gymnasium", "mujoco")
# Runs whose digest is one for every CPU kind: the compiled actor-critic's was the same on an
# Intel Xeon and an AMD EPYC. Torch's (ACER's) are recorded per CPU kind.
PORTABLE = {"actor_critic_cartpole_smoke"}
RUNS = {  # name: (overrides, seeds, episodes)
    "actor_critic_cartpole_smoke": (["profile=smoke"], [0, 1], 3),
    "acer_cartpole": (["algo=acer", "dt=0.1", "algo.memory=500", "algo.learning_starts=50",
                       "algo.batch_windows=8"], [0, 1], 2),
}


def _pins() -> dict[str, str]:
    lines = (ROOT / "constraints.txt").read_text().splitlines()
    pins = dict(line.split("==", 1) for line in lines if "==" in line)
    return {name: pins[name] for name in PINNED}


def _returns_digest(overrides: list[str], seeds: list[int], episodes: int) -> str:
    from acnoise_cli.config.compose import compose_config
    from acnoise_cli.train.jobs import run_batch

    cfg = compose_config([*overrides, "eval_episodes=0"])
    out = run_batch(resolve(cfg), seeds, episodes)
    return hashlib.sha256(np.asarray(out.returns, dtype=np.float64).tobytes()).hexdigest()


def cpu_kind() -> str:
    """'x86_64 AuthenticAMD AVX512': architecture, vendor, and the vector kernels torch uses."""
    import torch

    info = Path("/proc/cpuinfo")
    lines = info.read_text().splitlines() if info.is_file() else []
    vendor = next((line.split(":", 1)[1].strip() for line in lines
                   if line.startswith("vendor_id")), platform.processor() or "unknown")
    return f"{platform.machine()} {vendor} {torch.backends.cpu.get_cpu_capability()}"


def _record() -> None:
    anchor = json.loads(ANCHOR.read_text()) if ANCHOR.is_file() else {}
    records = anchor.get("returns_sha256", {}) if anchor.get("pins") == _pins() else {}
    for name, run in RUNS.items():
        records.setdefault("any" if name in PORTABLE else cpu_kind(), {})[name] = \
            _returns_digest(*run)
    anchor = {"pins": _pins(), "returns_sha256": records}
    ANCHOR.write_text(json.dumps(anchor, indent=2) + "\n")


@pytest.mark.parametrize("name", list(RUNS))
def test_smoke_returns_are_bit_identical_to_the_anchor(name):
    anchor = json.loads(ANCHOR.read_text())
    assert anchor["pins"] == _pins(), ("constraints.txt changed since the anchor was "
                                       "recorded: re-record it (module docstring)")
    installed = {n: metadata.version(n).split("+")[0] for n in PINNED}  # 2.13.0+cpu: 2.13.0
    if installed != anchor["pins"]:
        pytest.skip(f"the anchor holds with constraints.txt's pins; installed: {installed}")
    kind = "any" if name in PORTABLE else cpu_kind()
    records = anchor["returns_sha256"]
    if name not in records.get(kind, {}):
        pytest.skip(f"no anchor recorded on this CPU kind ({kind}; recorded: "
                    f"{', '.join(records)}): record one (module docstring)")
    assert _returns_digest(*RUNS[name]) == records[kind][name]


if __name__ == "__main__" and sys.argv[1:] == ["--record"]:
    _record()
