# @package _global_
# Fig. 3c: humanoid walking at δ = 0.03, white (paper σ 10) vs autocorrelated (σ 7, M 3);
# σ mapped ÷ 200 onto set-point radians (conf/task/humanoid.yaml). `task=walker` runs the
# planar walker instead (minutes rather than hours).
defaults:
  - override /task: humanoid
  - override /algo: acer
# Two ACER updates per step beat one per unit of wall time on the walker (four were worse);
# a 20k-step memory did no worse than 100k and keeps checkpoints small (humanoid: 236 MB).
# Step sizes: the paper's table has none, "because the algorithm applied calculates them
# autonomously" (its ref. [5]); here Adam's steps (README: Algorithms). On task=walker, 200
# episodes × 10 seeds, final return and episode length [95 % CI]: plain steps (actor 5e-5,
# critic 1e-3) white 196 [89, 309], 211 steps, autocorrelated 165 [80, 261], 167 steps,
# half the seeds falling sooner than untrained; Adam (actor 1e-5, critic 1e-2) white 295
# [255, 338], 293 [253, 335] steps, autocorrelated 351 [324, 377], 347 steps, every seed
# above untrained (~91 steps). Adam at actor 1e-4: white 229, 228 steps.
algo:
  updates_per_step: 2
  memory: 20000
  optimizer: adam
  actor_lr: 1.0e-5
  critic_lr: 1.0e-2
experiment:
  name: fig3c
  title: Humanoid walking
  requires_algo: acer
  claim: "With the autocorrelated policy (σ 7, M 3) learning is equally efficient as with white noise (σ 10), and the robot does not jerk."
  threshold: null           # return that counts as 'learned' (episodes-to-threshold)
  block: 10               # episodes per point of the learning curve
  arms:
    white: [policy=white, dt=0.03]
    autocorrelated: [policy=autocorrelated, dt=0.03, policy.sigma=0.035, policy.M=3]
