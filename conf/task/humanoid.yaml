# Humanoid walking (paper Sec. V-D, Bioloid): dm_control's humanoid driven by position servos
# (acnoise_cli/envs/servo.py: model, servo gains, standing pose, reward). Its standing pose
# leans dm_control's drawn pose back 0.027 rad at the ankles, soles on the floor: with a zero
# action it stands the whole 12 s (10 of 10 seeds, torso height within 0.5 mm); with white
# set-point noise σ 0.05 (below), untrained, it falls after 84 steps (2.5 s) on average.
name: humanoid
reference:          # the paper's "in [5]" row
  dt: 0.03
  # The paper's σ 10 (white) and 7 (M = 3) are in the Bioloid's set-point units, which it
  # does not name. Read as its Dynamixel AX-12 position units (1024 per 300°, 0.0051 rad),
  # they are 0.051 and 0.036 rad: here σ ÷ 200 = 0.05 and 0.035 rad (2.9° and 2.0°), in
  # radians of set-point offset (ACTION_SCALE = 1 rad). The ratio 10 : 7 and the powers
  # σ²δM (3 vs 4.4, × 1/(4·10⁴) here) are kept. On the walker, σ 0.1 knocked the robot
  # over whatever the policy did (untrained, it stood 58 steps at σ 0.1, 296 at 0.025).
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
