# task=bioloid plus a periodic reference gait (a motion primitive), as task=walker_gait is
# to task=walker: the set-point is q0 + gait(t) + action, and the policy also sees sin and cos
# of the gait's phase. The gait is designed by hand from four numbers (period 0.6 s, sway 0.1
# rad, knee 0.3 rad, swing 0.1 rad) by scripts/bioloid_gait.py, which also says how they were
# chosen; what it does alone: docs/tasks.md. Rewarded by conf/reward/walk_fast.yaml.
defaults:
  - bioloid
  - /reward@env: walk_fast
  - _self_
env:
  # Per servo [right hip_z, hip_x, hip_y, knee, ankle_y, ankle_x, left the same, right
  # shoulder_y, shoulder_x, elbow, left the same]: o + A sin(2π (t/T + φ)), rad.
  gait:
    period: 0.6
    amplitude: [0.0, 0.1, 0.18, 0.3, 0.18, 0.1, 0.0, -0.1, 0.18, 0.3, 0.18, -0.1,
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    offset: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
             0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    phase: [0.0, 0.0, 0.906, 0.5, 0.094, 0.5, 0.0, 0.5, 0.406, 0.0, 0.594, 0.0,
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # fractions of T: legs half a period apart
# Inputs [torso height, torso up-axis (3), 18 joint angles, 24 velocities, sin and cos of the
# gait's phase]: velocities × 0.1.
obs_scale: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
            0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
            0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 1, 1]
