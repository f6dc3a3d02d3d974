# The paper's scale: hours for the ACER panels, meant for a cluster (docs/running.md).
# Cart-Pole gets 12000 episodes so that the fine δ = 0.01 arm, about twice as slow to learn,
# also reaches its final performance (at 6000 it was still rising: docs/results.md).
# Half-Cheetah gets the episodes at which `reproduce fig3a --until-flat white` found the
# white arm's last 20 % flat (issue 14; docs/results.md), not the paper's 3000.
name: paper
episodes:
  cartpole: 12000
  half_cheetah: 1200
  humanoid: 3000
  bioloid: 3000
  walker: 3000
  dmc_cartpole_swingup: 3000
  dmc_cheetah_run: 3000
  gym: 3000
  dmc: 3000
