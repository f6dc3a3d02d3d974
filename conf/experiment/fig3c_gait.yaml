# @package _global_
# Fig. 3c's arms on task=walker_gait: the planar walker plus a periodic reference gait, ACER
# learning a correction to it (as in the paper's ref. [5]). Played open-loop the gait walks
# ~0.7 m/s but falls in ~30 % of episodes under σ 0.05 noise; a constant correction (hips
# −0.06, ankles −0.03 rad) stops every fall (40 of 40 episodes), so there is room to learn.
#
# Why these step sizes: the actor climbs the critic's slope, so the critic must track.
# With fig3c's critic step (Adam 1e-2) or a slower one, every seed's policy drifted the same
# way (knees straighter by 0.1–0.2 rad, which alone makes the gait fall more) and returns
# declined; with critic 3e-2 that drift is gone and the hips and ankles move the way that
# helps. Over 400 episodes (white, 10 seeds; actor 1e-5 unless said), final return and the
# share of episodes falling: critic 1e-3 286, 86 %; 1e-2 540, 34 %; 3e-2 589, 20 %; 1e-1 flat
# (572, 29 % at episode 256); critic 3e-2 with actor 5e-6 618, 18 % (actor 3e-5: 424, 58 %
# by episode 275); the same without the 20k-step critic-only warm-up 588, 24 %. The
# autocorrelated arm (σ 0.035, M 3) declines at either actor step: 500 and 503, 45–48 %
# falling (README).
defaults:
  - fig3c
  - override /task: walker_gait
  - _self_
algo:
  actor_lr: 5.0e-6
  critic_lr: 3.0e-2
  actor_warmup_steps: 20000
experiment:
  name: fig3c_gait
  title: Walking with a reference gait
