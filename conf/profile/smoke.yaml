# Seconds: for tests and a first look that everything runs.
name: smoke
episodes:
  cartpole: 3
  half_cheetah: 1
  humanoid: 2
  bioloid: 2
  walker: 2
  dmc_cartpole_swingup: 2
  dmc_cheetah_run: 2
  gym: 2
  dmc: 2
