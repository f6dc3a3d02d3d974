# The budget `make reproduce` runs: all of Fig. 3 in a quarter of an hour on 2 cores (its
# measured wall time: docs/results.md), so the sizes are set by time, never by a result.
# Fig. 3c's Bioloid: its actor starts after the critic's first 20k steps, near episode 150
# while the robot still falls, so 200 episodes is the least that shows the actor begin.
# Cart-Pole: where the δ = 0.1 white arm swings up and balances and the δ = 0.01 arm (10×
# the steps per episode) has begun to. The ACER tasks replay 256 windows per seed and step
# (the authors' intensity), so they get few episodes: enough to run the whole chain and
# see learning start, too few to judge the paper's claims (docs/results.md has the longer
# runs; the `paper` profile is for those).
name: quick
episodes:
  cartpole: 2500
  half_cheetah: 10
  humanoid: 20
  bioloid: 200
  walker: 200
  dmc_cartpole_swingup: 100
  dmc_cheetah_run: 100
  gym: 100
  dmc: 100
