# Minutes on a laptop. Cart-Pole: 2000 episodes, where the median δ = 0.1 white-noise seed
# swings up (the fine δ = 0.01 arm costs 10× more per episode). Half-Cheetah: 300 episodes,
# where both of Fig. 3a's arms run forward (at 100 they were still below a return of 0).
name: quick
episodes:
  cartpole: 2000
  half_cheetah: 300
  humanoid: 100
  walker: 200
  dmc_cartpole_swingup: 100
  dmc_cheetah_run: 100
