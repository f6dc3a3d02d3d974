"""Can the servo humanoid stand on one leg? A check behind task=humanoid's missing primitive.

Any walking gait, open-loop, passes through single support: one foot off the floor while
the body balances over the other. This searches (CMA-ES) static set-point offsets from the
standing pose, held for 12 s with no noise: the stance (right) leg's hip_x, ankle_x,
ankle_y and hip_y, the abdomen's sideways bend, and the lifted (left) leg's hip_y and knee.
Its objective is the share of the 12 s that the torso is up *and* the left foot is more
than LIFT m above the floor, averaged over 3 perturbed starts. The lift is ramped in over
the first RAMP_S seconds, so the weight can move across before the foot leaves.

    pip install -e ".[search]"
    python scripts/humanoid_single_support.py --seed 0 --generations 60
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from acnoise_cli.envs.mujoco.servo import ServoWalkerBatch

DT, DURATION, LIFT, RAMP_S = 0.03, 12.0, 0.02, 2.0
# (actuator index, what it is) for the 7 numbers searched
SERVOS = ((3, "right_hip_x"), (7, "right_ankle_x"), (8, "right_ankle_y"), (5, "right_hip_y"),
          (2, "abdomen_x"), (11, "left_hip_y"), (12, "left_knee"))
X0 = [0.0, 0.0, 0.0, 0.0, 0.0, -0.3, -0.6]  # the left thigh forward, its knee bent


def held(x: np.ndarray, starts: int = 3, seed: int = 0) -> tuple[float, float]:
    """(share of the time up on one foot, share of starts that fell) for offsets x."""
    rngs = [np.random.default_rng([seed, k]) for k in range(starts)]
    env = ServoWalkerBatch("humanoid", DT, rngs, DURATION, reward_factor=1.0)
    env.reset()
    foot = env.model.body("left_foot").id
    target = np.zeros((starts, 21))
    on_one, alive = np.zeros(starts), np.ones(starts, bool)
    for step in range(env.max_steps):
        ramp = min(1.0, (step + 1) * DT / RAMP_S)
        for value, (j, _) in zip(x, SERVOS, strict=True):
            target[:, j] = ramp * value
        _, _, term, _ = env.step(target)
        alive &= ~term
        lifted = np.array([d.xpos[foot, 2] for d in env.datas]) > LIFT + 0.03  # sole ~3 cm
        on_one += alive & lifted
        if not alive.any():
            break
    return float(on_one.mean() / env.max_steps), float((~alive).mean())


def main() -> None:
    from search_humanoid_gait import maximise  # beside this script

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--generations", type=int, default=60)
    args = ap.parse_args()
    best, es = maximise(lambda x: held(x, seed=args.seed)[0], X0, 0.1, args.seed,
                        args.generations, digits=3)
    share, fell = held(best, starts=10, seed=1000)
    print(json.dumps({"seed": args.seed, "generations": args.generations,
                      "evaluations": es.countevals,
                      "offsets": {name: round(float(v), 3)
                                  for v, (_, name) in zip(best, SERVOS, strict=True)},
                      "check_10_starts": {"share_on_one_foot": share, "falls": fell}}))


if __name__ == "__main__":
    main()
