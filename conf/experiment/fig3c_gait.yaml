# @package _global_
# Fig. 3c's arms and algorithm settings on task=walker_gait: the planar walker plus a
# periodic reference gait, ACER learning a correction to it (as in the paper's ref. [5]).
defaults:
  - fig3c
  - override /task: walker_gait
  - _self_
experiment:
  name: fig3c_gait
  title: Walking with a reference gait
  # Episodes until a block of 10 walks this fast [m/s]: 1.3 × the gait's own 0.77 m/s played
  # without noise, the margin by which learning must beat the primitive (issue 16), rounded.
  threshold_of: forward_speed
  threshold: 1.0
