"""Search dm_control's servo humanoid for a reference gait by CMA-ES, offline (none walks).

The gait is a sinusoid per servo, o + A sin(2π (t/T + φ)) (acnoise_cli/envs/servo.py). The
search sees a mirror-symmetric gait of the legs only, 18 numbers: the period T; for the
right leg's hip_y, knee, ankle_y, hip_x and ankle_x an offset, an amplitude and a phase
(hip_y's phase is the reference, 0); the abdomen's sideways sway (amplitude, phase) and its
forward lean (offset). The left leg plays the right one half a period later, mirrored: its
hip_x has the mirrored axis, so it takes the same angles, while its ankle_x has the same
axis, so it takes their negatives. Arms and the other servos hold the standing pose.

Objective (maximised), averaged over `--starts` perturbed starts, played open-loop through
the env (zero action, no set-point noise) for 12 s: the torso's forward displacement [m]
(until the fall, if it falls), plus the share of the 12 s it stayed up, minus FALL_COST for
a fall. Without the last two, the search found a slow forward topple (0.06 m/s, every start
falling). Seed, budget and result are printed. No result walked (docs/results.md,
2026-12-17), so no task takes one; scripts/bioloid_gait.py reuses `walk` for the Bioloid.

    pip install -e ".[search]"
    python scripts/search_humanoid_gait.py --seed 0 --generations 150 --starts 3 \\
        --sigma0 0.03 --from-standing
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from acnoise_cli.envs.mujoco.servo import ServoWalkerBatch

DT = 0.03
DURATION = 12.0
N_SERVOS = 21
LEG = {"hip_x": (3, 9), "hip_y": (5, 11), "knee": (6, 12), "ankle_x": (7, 13),
       "ankle_y": (8, 14)}  # (right, left) actuator index
MIRROR_SIGN = {"hip_x": 1.0, "hip_y": 1.0, "knee": 1.0, "ankle_x": -1.0, "ankle_y": 1.0}
ABDOMEN_Y, ABDOMEN_X = 0, 2
JOINTS = ("hip_y", "knee", "ankle_y", "hip_x", "ankle_x")
FALL_COST = 3.0  # m of displacement a fall costs in the objective
# x0: a small stepping motion (knee bends in the swing, a quarter period behind the hip)
X0 = [1.0,                      # period T [s]
      0.0, 0.1,                 # hip_y offset, amplitude (phase 0)
      -0.1, 0.1, -0.25,         # knee
      0.0, 0.05, 0.0,           # ankle_y
      0.0, 0.02, 0.25,          # hip_x
      0.0, 0.02, 0.25,          # ankle_x
      0.02, 0.25,               # abdomen_x amplitude, phase
      0.0]                      # abdomen_y offset (forward lean)


def gait_from(x: np.ndarray) -> dict:
    """The env's gait config (21 servos) from the search's 18 numbers."""
    amp, off, ph = np.zeros(N_SERVOS), np.zeros(N_SERVOS), np.zeros(N_SERVOS)
    period, rest = float(abs(x[0])) + 0.3, list(x[1:])
    for joint in JOINTS:
        o, a = rest.pop(0), rest.pop(0)
        p = 0.0 if joint == "hip_y" else rest.pop(0)
        right, left = LEG[joint]
        sign = MIRROR_SIGN[joint]
        off[right], amp[right], ph[right] = o, a, p
        off[left], amp[left], ph[left] = sign * o, sign * a, p + 0.5
    amp[ABDOMEN_X], ph[ABDOMEN_X] = rest.pop(0), rest.pop(0)
    off[ABDOMEN_Y] = rest.pop(0)
    return {"period": period, "amplitude": amp.tolist(), "offset": off.tolist(),
            "phase": ph.tolist()}


def walk(gait: dict, starts: int, seed: int, sigma: float = 0.0, robot: str = "humanoid",
         drift: bool = False) -> tuple[np.ndarray, ...]:
    """(forward displacement [m], fell, share of the episode up) per start, open-loop, with
    optional white set-point noise; with `drift`, also the sideways displacement [m] at the
    end."""
    rngs = [np.random.default_rng([seed, k]) for k in range(starts)]
    noise = np.random.default_rng([seed, 99])
    env = ServoWalkerBatch(robot, DT, rngs, DURATION, reward_factor=1.0, gait=gait)
    env.reset()
    x0 = np.array([d.qpos[0] for d in env.datas])
    y0 = np.array([d.qpos[1] for d in env.datas])
    x, alive, up = x0.copy(), np.ones(starts, bool), np.zeros(starts)
    for _ in range(env.max_steps):
        _, _, term, _ = env.step(sigma * noise.standard_normal((starts, env.action_dim)))
        now = np.array([d.qpos[0] for d in env.datas])
        x = np.where(alive, now, x)
        alive &= ~term
        up += alive
        if not alive.any():
            break
    sideways = np.array([d.qpos[1] for d in env.datas]) - y0
    return (x - x0, ~alive, up / env.max_steps) + ((sideways,) if drift else ())


def objective(x: np.ndarray, starts: int, seed: int) -> float:
    """What the search maximises (module doc)."""
    dist, fell, up = walk(gait_from(x), starts, seed)
    return float(np.mean(dist + up - FALL_COST * fell))


def maximise(score, x0, sigma0: float, seed: int, generations: int, digits: int):
    """(the best x seen, the CMA-ES state) after `generations` of maximising score(x),
    printing each generation's best; CMA-ES seeded with seed + 1."""
    import cma

    es = cma.CMAEvolutionStrategy(x0, sigma0, {"seed": seed + 1, "verbose": -9})
    began, best = time.time(), (np.inf, None)
    for gen in range(generations):
        xs = es.ask()
        losses = [-score(np.asarray(x)) for x in xs]
        es.tell(xs, losses)
        if min(losses) < best[0]:
            best = (min(losses), np.asarray(xs[int(np.argmin(losses))]))
        print(f"gen {gen + 1}: best {-min(losses):.{digits}f}, so far {-best[0]:.{digits}f}, "
              f"{time.time() - began:.0f} s", flush=True)
    return best[1], es


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--generations", type=int, default=60)
    ap.add_argument("--starts", type=int, default=3)
    ap.add_argument("--sigma0", type=float, default=0.1)
    ap.add_argument("--from-standing", action="store_true",
                    help="start at the standing pose (every amplitude and offset 0)")
    args = ap.parse_args()
    x0 = np.r_[X0[0], np.zeros(len(X0) - 1)] if args.from_standing else np.asarray(X0)
    best, es = maximise(lambda x: objective(x, args.starts, args.seed), x0, args.sigma0,
                        args.seed, args.generations, digits=2)
    gait = gait_from(best)
    rounded = {k: (round(v, 3) if k == "period" else [round(u, 3) for u in v])
               for k, v in gait.items()}
    report = {"seed": args.seed, "generations": args.generations, "starts": args.starts,
              "popsize": es.popsize, "evaluations": es.countevals, "x": best.tolist(),
              "gait": rounded}
    for sigma in (0.0, 0.05):
        dist, fell, up = walk(rounded, 10, seed=1000, sigma=sigma)
        report[f"check_sigma{sigma}"] = {"speed_m_s": float((dist / (up * DURATION)).mean()),
                                         "falls": float(fell.mean())}
    print(json.dumps(report))


if __name__ == "__main__":
    main()
