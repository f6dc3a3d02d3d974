# The paper's scale: hours, meant for a cluster. Cart-Pole: 12000 episodes, so that the fine
# δ = 0.01 arm, about twice as slow to learn, also gets to its final performance: at 6000 its
# median seed was still rising (148, white's 175) and one of ten was still stuck where the
# pole hangs still; by 12000 it had climbed out (measured: 5.7 min for Fig. 3b on a 2-core
# machine; δ = 0.1 white converges by ~2500).
name: paper
episodes:
  cartpole: 12000
  half_cheetah: 3000
  humanoid: 3000
  walker: 3000
  dmc_cartpole_swingup: 3000
  dmc_cheetah_run: 3000
  gym: 3000
  dmc: 3000
