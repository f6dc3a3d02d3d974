# @package _global_
# Fig. 3c: humanoid walking at δ = 0.03, white (paper σ 10) vs autocorrelated (σ 7, M 3);
# σ mapped ÷ 200 onto set-point radians (docs/tasks.md). The robot is a Bioloid-sized
# humanoid walking on a reference gait, ACER learning a correction to it (as in the paper's
# ref. [5]). `task=humanoid` runs dm_control's humanoid without a gait (the earlier preset),
# `experiment=fig3c_gait` the planar walker with one.
defaults:
  - override /task: bioloid_gait
  - override /algo: acer
# Step sizes: the paper's table has none, "because the algorithm applied calculates them
# autonomously" (its ref. [5]); here Adam's, the same for both arms (docs/algorithms.md).
# The critic's gave fig3c_gait's white arm its best final return of five, 1e-3 … 1e-1 (200
# episodes). The actor's and its start after the critic's first 20k steps, so that the actor
# climbs a slope the critic tracks, were chosen on fig3c_gait, and every gait task takes
# them. The 20k-step memory keeps checkpoints small. How these were chosen: docs/results.md.
algo:
  memory: 20000
  actor_lr: 5.0e-6
  actor_warmup_steps: 20000
  critic_lr: 1.0e-2
experiment:
  name: fig3c
  title: Humanoid walking
  requires_algo: acer
  servo_health: true      # summary.md and the figure add servo temperature (metrics.ServoThermal)
  claim: "With the autocorrelated policy (σ 7, M 3) learning is equally efficient as with white noise (σ 10), and the robot does not jerk."
  # Episodes until a block of 10 walks this fast [m/s]: 1.3 × the gait's own 0.055 m/s played
  # without noise, the margin by which learning must beat the primitive (issue 16), rounded up.
  threshold_of: forward_speed
  threshold: 0.072
  block: 10               # episodes per point of the learning curve
  arms:
    white: [policy=white, dt=0.03]
    autocorrelated: [policy=autocorrelated, dt=0.03, policy.sigma=0.035, policy.M=3]
