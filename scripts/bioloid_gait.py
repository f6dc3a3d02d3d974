"""The Bioloid's reference gait (task=bioloid_gait), designed by hand from four numbers.

A servo-driven biped walks open-loop the way small servo robots are usually made to: sway the
hips sideways so the weight rests on one foot, lift the other by bending its knee, swing it
forward, and repeat on the other side. Each part is a sinusoid of the period T, and so is
their sum on each servo (acnoise_cli/envs/mujoco/servo.py, `Gait`):

- sway: both hip_x +S sin(2π t/T) and both ankle_x −S sin(2π t/T) (the body shifts as a
  parallelogram, soles level; +hip_x moves the body right, onto the right foot);
- lift: the knee K sin(·) on the unloaded leg's half-period, hip_y and ankle_y each −K/2 of it,
  so the sole stays level while the foot rises;
- swing: hip_y F cos(·) on the lifted leg (back to front while it is up), ankle_y −F cos(·).

The left leg plays the right one half a period later, mirrored (roll joints change sign).
Arms and hip_z hold the standing pose.

`--grid` plays each of 27 gaits (T 0.6/0.8/1.0 s, S 0.1/0.15/0.2 rad, F 0.1/0.15/0.25 rad,
K 0.3 rad) open-loop from 10 perturbed starts, without noise and with the paper's white
noise (σ 0.05 rad), 12 s each. The committed gait is the grid's rule, not its best: of the
gaits that walk at least 0.05 m/s without falling from any noise-free start, the one that
drifts least sideways (a straight, slow, imperfect gait leaves learning something to do).
Without `--grid` it prints that gait's config and its baseline.

    python scripts/bioloid_gait.py --grid
"""

from __future__ import annotations

import argparse
import itertools
import json

import numpy as np
from search_humanoid_gait import DT, DURATION, walk

N_SERVOS = 18
RIGHT = {"hip_x": 1, "hip_y": 2, "knee": 3, "ankle_y": 4, "ankle_x": 5}  # actuator index
LEFT_OFFSET = 6  # the left leg's servos follow the right leg's, in the same order
ROLL = ("hip_x", "ankle_x")  # mirrored by a change of sign
CHOSEN = {"period": 0.6, "sway": 0.1, "knee": 0.3, "swing": 0.1}
GRID = {"period": (0.6, 0.8, 1.0), "sway": (0.1, 0.15, 0.2), "knee": (0.3,),
        "swing": (0.1, 0.15, 0.25)}
MIN_SPEED = 0.05  # m/s: the rule's floor (module doc)


def right_leg(sway: float, knee: float, swing: float) -> dict[str, complex]:
    """Each right-leg servo's sinusoid as a phasor A e^{2πiφ} of A sin(2π (t/T + φ))."""
    def phasor(amplitude: float, phase: float) -> complex:
        return amplitude * np.exp(2j * np.pi * phase)

    lift = phasor(knee, 0.5)  # the right knee bends while the body sways left (phase ½)
    forward = phasor(swing, 0.75)  # cos(·) shifted by ½: the right leg swings while lifted
    return {"hip_x": phasor(sway, 0.0), "ankle_x": phasor(-sway, 0.0), "knee": lift,
            "hip_y": -lift / 2 + forward, "ankle_y": -lift / 2 - forward}


def gait_config(period: float, sway: float, knee: float, swing: float) -> dict:
    """The env's gait config (18 servos), rounded to 3 decimals."""
    amp, off, ph = np.zeros(N_SERVOS), np.zeros(N_SERVOS), np.zeros(N_SERVOS)
    for joint, z in right_leg(sway, knee, swing).items():
        right, left = RIGHT[joint], RIGHT[joint] + LEFT_OFFSET
        sign = -1.0 if joint in ROLL else 1.0
        amp[right], ph[right] = abs(z), (np.angle(z) / (2 * np.pi)) % 1.0
        amp[left], ph[left] = sign * amp[right], (ph[right] + 0.5) % 1.0
    return {"period": period, "amplitude": [round(float(v), 3) for v in amp],
            "offset": [round(float(v), 3) for v in off], "phase": [round(float(v), 3) for v in ph]}


def baseline(gait: dict, sigma: float) -> dict:
    """Speed [m/s] until the fall, share of falls and mean sideways drift [m], 10 starts."""
    dist, fell, up, drift = walk(gait, 10, seed=1000, sigma=sigma, robot="bioloid",
                                 drift=True)
    return {"speed_m_s": round(float(np.mean(dist / (up * DURATION))), 4),
            "falls": float(fell.mean()), "drift_m": round(float(np.abs(drift).mean()), 3)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", action="store_true", help="play the grid and apply the rule")
    args = ap.parse_args()
    if not args.grid:
        gait = gait_config(**CHOSEN)
        print(json.dumps({"dt": DT, "parameters": CHOSEN, "gait": gait,
                          "no_noise": baseline(gait, 0.0), "sigma0.05": baseline(gait, 0.05)}))
        return
    keys, rows = list(GRID), []
    for values in itertools.product(*GRID.values()):
        params = dict(zip(keys, values, strict=True))
        gait = gait_config(**params)
        row = {**params, "no_noise": baseline(gait, 0.0), "sigma0.05": baseline(gait, 0.05)}
        rows.append(row)
        print(json.dumps(row), flush=True)
    walks = [r for r in rows if r["no_noise"]["falls"] == 0
             and r["no_noise"]["speed_m_s"] >= MIN_SPEED]
    chosen = min(walks, key=lambda r: (r["no_noise"]["drift_m"], -r["no_noise"]["speed_m_s"]))
    print("chosen:", json.dumps(chosen))


if __name__ == "__main__":
    main()
