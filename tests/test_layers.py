"""The import contracts of pyproject.toml: kept by the package, and broken by an upward import."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
LINT = Path(sys.executable).parent / "lint-imports"


def _lint(package_parent: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(LINT), "--config", str(ROOT / "pyproject.toml"), "--no-cache"],
                          cwd=package_parent, capture_output=True, text=True, timeout=120,
                          env={"PYTHONPATH": str(package_parent), "PATH": "/usr/bin:/bin"})


@pytest.fixture(scope="module")
def lint_available():
    if not LINT.exists():
        pytest.fail(f"{LINT} is missing: install the test extra (import-linter)")


def test_the_package_keeps_its_contracts(lint_available):
    out = _lint(ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "2 kept, 0 broken" in out.stdout


@pytest.mark.parametrize("module, line, contract", [
    ("core/timescale.py", "import acnoise_cli.train.trainer", "Layers"),
    ("store/files.py", "from acnoise_cli.analysis import fig3", "Layers"),
    ("envs/cartpole.py", "import acnoise_cli.algos", "Layers"),  # siblings: independent
    ("train/jobs.py", "import omegaconf", "no Hydra or omegaconf"),
])
def test_an_upward_import_breaks_a_contract(tmp_path, lint_available, module, line, contract):
    shutil.copytree(ROOT / "acnoise_cli", tmp_path / "acnoise_cli",
                    ignore=shutil.ignore_patterns("__pycache__"))
    target = tmp_path / "acnoise_cli" / module
    target.write_text(target.read_text() + f"\n{line}  # an import against the layers\n")
    out = _lint(tmp_path)
    assert out.returncode != 0
    assert "1 broken" in out.stdout and contract in out.stdout.split("BROKEN")[0]
