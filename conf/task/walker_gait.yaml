# task=walker plus a periodic reference gait (a motion primitive): the set-point is
# q0 + gait(t) + action, and the policy also sees sin and cos of the gait's phase. The
# formula, how this gait was found and what it does alone: docs/tasks.md.
# Rewarded by conf/reward/walk_fast.yaml; the walker's earlier reward (alive bonus 1, no
# fall penalty) is `task.env.alive_bonus=1.0 task.env.fall_penalty=0.0`.
defaults:
  - walker
  - /reward@env: walk_fast
  - _self_
env:
  # Per servo [right hip, knee, ankle, left hip, knee, ankle]: o + A sin(2π (t/T + φ)), rad.
  gait:
    period: 1.542       # T [s]
    amplitude: [0.40, 0.257, 0.145, 0.40, 0.257, 0.145]
    offset: [0.066, -0.169, 0.147, 0.066, -0.169, 0.147]
    phase: [0.0, -0.453, 0.326, 0.5, 0.047, 0.826]  # fractions of T: legs half a period apart
# Inputs [torso height, sin and cos of pitch, 6 joint angles, 9 velocities, sin and cos of the
# gait's phase]: velocities × 0.1.
obs_scale: [1, 1, 1, 1, 1, 1, 1, 1, 1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 1, 1]
