# @package _global_
# Fig. 3c: humanoid walking at δ = 0.03, white (paper σ 10) vs autocorrelated (σ 7, M 3);
# σ mapped ÷ 200 onto set-point radians (docs/tasks.md). `task=walker` runs the planar
# walker instead (minutes rather than hours).
defaults:
  - override /task: humanoid
  - override /algo: acer
# Step sizes: the paper's table has none, "because the algorithm applied calculates them
# autonomously" (its ref. [5]); here Adam's, the same for both arms (docs/algorithms.md).
# The critic's gave fig3c_gait's white arm its best final return of five, 1e-3 … 1e-1 (200
# episodes; the humanoid costs too much to sweep); fig3c_gait inherits it. The 20k-step
# memory keeps checkpoints small. How these were chosen: docs/results.md.
algo:
  memory: 20000
  actor_lr: 1.0e-5
  critic_lr: 1.0e-2
experiment:
  name: fig3c
  title: Humanoid walking
  requires_algo: acer
  servo_health: true      # summary.md and the figure add servo temperature (metrics.ServoThermal)
  claim: "With the autocorrelated policy (σ 7, M 3) learning is equally efficient as with white noise (σ 10), and the robot does not jerk."
  threshold: null           # null: no return threshold, so no episodes-to-threshold on this panel
  block: 10               # episodes per point of the learning curve
  arms:
    white: [policy=white, dt=0.03]
    autocorrelated: [policy=autocorrelated, dt=0.03, policy.sigma=0.035, policy.M=3]
