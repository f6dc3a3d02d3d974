# A light planar stand-in for humanoid walking: dm_control's walker driven by position servos
# (acnoise_cli/envs/mujoco/servo.py). Same δ, σ mapping and reward as task=humanoid.
name: walker
reference:
  dt: 0.03
  sigma: 0.05         # the paper's σ 10 ÷ 200, in radians of set-point (see humanoid.yaml)
  M: 1
  gamma: 0.99
  lam: 0.9
  # Tuned here (docs/tasks.md); the paper gives none for [5].
  actor_lr: 5.0e-5
  critic_lr: 1.0e-3
env:
  robot: walker
  duration: 12.0      # simulated seconds per episode: 400 steps at δ = 0.03
  alive_bonus: 1.0    # per 0.03 s, scaled with δ like every other reward
  fall_penalty: 0.0   # unscaled terminal reward when the torso drops below 0.8 m
  gait: null          # no reference gait: the action is the whole offset (task=walker_gait: one)
# Inputs [torso height, sin and cos of pitch, 6 joint angles, 9 velocities]: velocities × 0.1.
obs_scale: [1, 1, 1, 1, 1, 1, 1, 1, 1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
