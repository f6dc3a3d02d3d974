"""Compare two results stores byte for byte: the same run names, the same logs per seed.

For a refactor that must not change any number: train the same commands into two stores,
before and after, then

    python scripts/compare_stores.py STORE_BEFORE STORE_AFTER

config.yaml is reported apart, since it records results_dir.
"""

import sys
from pathlib import Path

LOGS = ("episodes.csv", "eval.csv", "baseline.csv")


def compare(before: Path, after: Path) -> int:
    a, b = before / "runs", after / "runs"
    names_a, names_b = {p.name for p in a.iterdir()}, {p.name for p in b.iterdir()}
    for name in sorted(names_a ^ names_b):
        print(f"only in {'before' if name in names_a else 'after'}: {name}")
    differ = compared = 0
    for name in sorted(names_a & names_b):
        for seed_dir in sorted((a / name).glob("seed*")):
            for log in (*LOGS, "config.yaml"):
                old, new = seed_dir / log, b / name / seed_dir.name / log
                if not old.exists() and not new.exists():
                    continue
                same = old.exists() and new.exists() and old.read_bytes() == new.read_bytes()
                if log in LOGS:
                    compared += 1
                    differ += not same
                if not same:
                    print(f"differs: {name}/{seed_dir.name}/{log}")
    print(f"{compared} logs compared, {differ} differ; run names "
          f"{'equal' if names_a == names_b else 'differ'}")
    return int(differ > 0 or names_a != names_b)


if __name__ == "__main__":
    sys.exit(compare(Path(sys.argv[1]), Path(sys.argv[2])))
