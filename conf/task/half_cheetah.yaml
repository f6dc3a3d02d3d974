# Half-Cheetah (paper Sec. V-B): gymnasium's MuJoCo HalfCheetah-v5, δ = frame_skip × 0.01 s.
name: half_cheetah
reference:          # the paper's "in [8]" row, σ mapped onto this env's action range
  dt: 0.02
  # The paper's σ = 5 (white) and 3 (M = 3) are in its own cat-robot's control units; here
  # actions are gymnasium's ctrl in [−1, 1] (torque = ctrl × gear). Dividing by 10 keeps the
  # paper's ratios: σ 5 : 3 → 0.5 : 0.3, and powers σ²δM 0.5 vs 0.54 (× 1/100 here).
  sigma: 0.5
  M: 1
  gamma: 0.99
  lam: 0.9
  # The paper's β = 1e-5 (both) suits its own networks and inputs; with these (40 tanh units,
  # scaled inputs below) 1e-5 barely moved in 100 episodes. Tuned here on 10 seeds × 100
  # episodes (see the README's Half-Cheetah figures): the actor 10×, the critic 100×.
  actor_lr: 1.0e-4
  critic_lr: 1.0e-3
env:
  duration: 20.0    # simulated seconds per episode: gymnasium's 1000 steps at δ = 0.02
# Network inputs = obs × obs_scale: 8 positions (rad, m) as they are, 3 body velocities × 0.5,
# 6 joint velocities × 0.2 (their std is 3–4 rad/s under σ 0.5 noise, the angles' 0.04–0.18):
# unscaled, the policy mean followed the fast velocities and its increments grew 50-fold.
obs_scale: [1, 1, 1, 1, 1, 1, 1, 1, 0.5, 0.5, 0.5, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
