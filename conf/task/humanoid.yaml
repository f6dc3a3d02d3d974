# Humanoid walking (paper Sec. V-D, Bioloid): dm_control's humanoid driven by position servos
# (acnoise_cli/envs/mujoco/servo.py: model, servo gains, standing pose, reward). The servos,
# the standing pose, σ's units and how each was chosen: docs/tasks.md.
name: humanoid
reference:          # the paper's "in [5]" row
  dt: 0.03
  # The paper's σ 10 (white) and 7 (M = 3), read as Dynamixel AX-12 position units
  # (0.0051 rad), ÷ 200: radians of set-point offset (ACTION_SCALE = 1 rad).
  sigma: 0.05
  M: 1
  gamma: 0.99
  lam: 0.9
  actor_lr: 5.0e-5     # tuned on the walker (the paper gives none for [5])
  critic_lr: 1.0e-3
env:
  robot: humanoid
  duration: 12.0      # simulated seconds per episode: 400 steps at δ = 0.03
  alive_bonus: 1.0    # per 0.03 s, scaled with δ like every other reward
  fall_penalty: 0.0   # unscaled terminal reward when the torso drops below 0.9 m
  gait: null          # no reference gait (servo.py): the policy sets the whole offset
# Inputs [torso height, torso up-axis (3), 21 joint angles, 27 velocities]: velocities × 0.1.
obs_scale: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
            0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
            0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
