# Half-Cheetah (paper Sec. V-B): gymnasium's MuJoCo HalfCheetah-v5, δ = frame_skip × 0.01 s.
# How σ, the step sizes and the input scales were chosen: docs/tasks.md.
name: half_cheetah
reference:          # the paper's "in [8]" row, σ mapped onto this env's action range
  dt: 0.02
  # The paper's σ = 5 (white) and 3 (M = 3) are in its own cat-robot's control units; here
  # actions are gymnasium's ctrl in [−1, 1]. Dividing by 10 keeps the paper's ratios.
  sigma: 0.5
  M: 1
  gamma: 0.99
  lam: 0.9
  # Tuned here, not the paper's β = 1e-5, which barely moved these networks.
  actor_lr: 1.0e-4
  critic_lr: 1.0e-3
env:
  duration: 20.0    # simulated seconds per episode: gymnasium's 1000 steps at δ = 0.02
# Network inputs = obs × obs_scale: 8 positions (rad, m) as they are, 3 body velocities × 0.5,
# 6 joint velocities × 0.2, so that the fast joint velocities do not dominate the policy mean.
obs_scale: [1, 1, 1, 1, 1, 1, 1, 1, 0.5, 0.5, 0.5, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
