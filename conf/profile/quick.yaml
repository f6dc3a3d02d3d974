# Minutes on a laptop. Cart-Pole: 2000 episodes, where δ = 0.1 white noise first averages a
# return ≥ 100 over 10 seeds (the fine δ = 0.01 arm costs 10× more per episode).
name: quick
episodes:
  cartpole: 2000
  half_cheetah: 100
  humanoid: 100
  walker: 100
  dmc_cartpole_swingup: 100
  dmc_cheetah_run: 100
