"""Fit the float32 tanh of `acnoise_cli.algos.mlp_kernels.tanh32_inplace` (run once, offline).

    .venv/bin/python scripts/fit_tanh32.py

tanh(x) ≈ x · P(t) / Q(t), t = (x/9)², on |x| ≤ 9 (beyond it tanh rounds to ±1 in float32),
with P of degree 6 and Q of degree 3 in t, Q(0) = 1. Linearised least squares, reweighted by
the last Q (Sanathanan–Koerner), then Lawson's reweighting towards the minimax error. Prints
the coefficients as float32 and the largest error of the float32 evaluation, clamped as the
kernel clamps, against float64 tanh over [−12, 12]. Deterministic: no random draws.
"""

from __future__ import annotations

import numpy as np

CLAMP = 9.0
DEG_P, DEG_Q = 6, 3


def fit(sk_iterations: int = 30, lawson_iterations: int = 200) -> tuple[np.ndarray, np.ndarray]:
    x = CLAMP * (0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, 20001)))  # dense near 0 and 9
    y, t = np.tanh(x), (x / CLAMP) ** 2
    weight, q_last = np.ones_like(x), np.ones_like(x)
    for it in range(sk_iterations + lawson_iterations):
        rows = np.hstack([x[:, None] * t[:, None] ** np.arange(DEG_P + 1),
                          -y[:, None] * t[:, None] ** np.arange(1, DEG_Q + 1)])
        scale = np.sqrt(weight) / q_last
        coef = np.linalg.lstsq(rows * scale[:, None], y * scale, rcond=None)[0]
        p, q = coef[:DEG_P + 1], np.concatenate([[1.0], coef[DEG_P + 1:]])
        q_last = np.polyval(q[::-1], t)
        if it >= sk_iterations:
            weight = weight * np.abs(x * np.polyval(p[::-1], t) / q_last - y)
            weight /= weight.sum()
    return p.astype(np.float32), q.astype(np.float32)


def evaluate_float32(p: np.ndarray, q: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The kernel's arithmetic, in numpy float32 (Horner in t, as written there)."""
    c = np.clip(x.astype(np.float32), -CLAMP, CLAMP)
    u = c * np.float32(1.0 / CLAMP)
    t = u * u
    num, den = np.zeros_like(t), np.zeros_like(t)
    for coef in p[::-1]:
        num = num * t + coef
    for coef in q[::-1]:
        den = den * t + coef
    return np.clip(num * c / den, -1.0, 1.0)


def main() -> None:
    p, q = fit()
    x = np.linspace(-12.0, 12.0, 4_000_001).astype(np.float32)
    err = np.abs(evaluate_float32(p, q, x).astype(np.float64) - np.tanh(x.astype(np.float64)))
    print("P:", ", ".join(repr(float(c)) for c in p))
    print("Q:", ", ".join(repr(float(c)) for c in q))
    print(f"largest error of the float32 evaluation on [-12, 12]: {err.max():.3g}")


if __name__ == "__main__":
    main()
