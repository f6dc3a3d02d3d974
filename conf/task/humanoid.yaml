# Humanoid walking (paper Sec. V-D, Bioloid): dm_control's humanoid driven by position servos
# (acnoise_cli/envs/servo.py: model, servo gains, reward).
name: humanoid
reference:          # the paper's "in [5]" row
  dt: 0.03
  # The paper's σ 10 (white) and 7 (M = 3) are in the Bioloid's own set-point units, which it
  # does not state. Here an action is a set-point offset in radians (ACTION_SCALE = 1 rad),
  # and σ ÷ 100 gives 0.1 rad (5.7°) and 0.07 rad: the paper's ratio 10 : 7 and its powers
  # σ²δM (3 vs 4.4, × 1/10⁴ here) are kept.
  sigma: 0.1
  M: 1
  gamma: 0.99
  lam: 0.9
  actor_lr: 1.0e-4     # as tuned for ACER on Half-Cheetah (the paper gives none for [5])
  critic_lr: 1.0e-3
env:
  robot: humanoid
  duration: 12.0      # simulated seconds per episode: 400 steps at δ = 0.03
  alive_bonus: 1.0    # per 0.03 s, scaled with δ like every other reward
  fall_penalty: 0.0   # unscaled terminal reward when the torso drops below 0.9 m
# Inputs [torso height, torso up-axis (3), 21 joint angles, 27 velocities]: velocities × 0.1.
obs_scale: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
            0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
            0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
