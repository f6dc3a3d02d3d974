# @package _global_
# Fig. 3c's arms on task=walker_gait: the planar walker plus a periodic reference gait, ACER
# learning a correction to it (as in the paper's ref. [5]). The critic takes Fig. 3c's step
# and learns alone for the first 20k steps, so that the actor climbs a slope the critic
# tracks (how these were chosen: docs/results.md).
defaults:
  - fig3c
  - override /task: walker_gait
  - _self_
algo:
  actor_lr: 5.0e-6
  actor_warmup_steps: 20000
experiment:
  name: fig3c_gait
  title: Walking with a reference gait
  # Episodes until a block of 10 walks this fast [m/s]: 1.3 × the gait's own 0.77 m/s played
  # without noise, the margin by which learning must beat the primitive (issue 16), rounded.
  threshold_of: forward_speed
  threshold: 1.0
