# Humanoid walking (paper Sec. V-D) on a Bioloid-sized humanoid: 18 position servos with the
# Dynamixel AX-12A's torque, 1.7 kg, 0.37 m (acnoise_cli/envs/mujoco/assets/bioloid.xml; the
# model, its servos, its standing crouch and what is assumed: docs/tasks.md). δ, σ and the
# step sizes as task=humanoid's; σ 0.05 rad is the paper's σ 10 in the AX-12's own units.
name: bioloid
reference:          # the paper's "in [5]" row
  dt: 0.03
  sigma: 0.05         # the paper's σ 10 in AX-12 position units (0.0051 rad), ÷ 200 as elsewhere
  M: 1
  gamma: 0.99
  lam: 0.9
  actor_lr: 5.0e-5     # as task=humanoid (tuned on the walker; the paper gives none for [5])
  critic_lr: 1.0e-3
env:
  robot: bioloid
  duration: 12.0      # simulated seconds per episode: 400 steps at δ = 0.03
  alive_bonus: 1.0    # per 0.03 s, scaled with δ like every other reward
  fall_penalty: 0.0   # unscaled terminal reward when the torso drops below 0.18 m
  gait: null          # no reference gait: the action is the whole offset (task=bioloid_gait: one)
# Inputs [torso height, torso up-axis (3), 18 joint angles, 24 velocities]: velocities × 0.1.
obs_scale: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
            0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
            0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
