# Cart-Pole Swing-Up (paper Sec. V-C; task from Doya 2000, setup from Wawrzyński 2009).
# The task, its constants and how they were chosen: docs/tasks.md.
name: cartpole
reference:          # the paper's "in [8]" row: the setup that was tuned, at its δ
  dt: 0.1
  sigma: 2.0
  M: 1
  gamma: 0.95
  lam: 0.5
  actor_lr: 0.003
  critic_lr: 0.003
env:                # environment constructor arguments (acnoise_cli/envs/cartpole.py)
  duration: 20.0    # simulated seconds per episode
  physics_dt: 0.01  # fixed inner integration step; dt must be a multiple of it
  terminal_penalty: -60.0  # unscaled reward for leaving the track (cartpole.py: why this value)
# Network inputs = obs × obs_scale for [x, ẋ, sin θ, cos θ, θ̇]. sin θ ×3 and θ̇ ×0.5 let the
# small initial network express balancing gains (an LQR balancer needs ≈ 24 N/rad, 6 N·s/rad);
# x ×1, because ×0.5 and ×2 sent more seeds into pushing off the track (docs/tasks.md).
obs_scale: [1.0, 0.5, 3.0, 1.0, 0.5]
