# Minutes on a laptop: the budget `make reproduce` runs (its measured time: docs/results.md).
# Cart-Pole: where the δ = 0.1 white arm swings up and balances (the δ = 0.01 arm costs 10×
# more per episode and is still learning there). The ACER tasks replay 256 windows per
# seed and step (the authors' intensity), so they get few episodes: enough to see learning
# start, too few to judge the paper's claims (docs/results.md has the longer runs).
name: quick
episodes:
  cartpole: 4000
  half_cheetah: 10
  humanoid: 50
  walker: 200
  dmc_cartpole_swingup: 100
  dmc_cheetah_run: 100
  gym: 100
  dmc: 100
