# DeepMind Control Suite cheetah/run, δ = its control timestep (physics step 0.01 s).
name: dmc_cheetah_run
reference:          # the paper's Half-Cheetah row, σ mapped ÷ 10 onto ctrl in [−1, 1]
  dt: 0.02          # (as for task=half_cheetah)
  sigma: 0.5
  M: 1
  gamma: 0.99
  lam: 0.9
  actor_lr: 1.0e-5  # the paper's β, not re-tuned (task=half_cheetah takes 1e-4 and 1e-3)
  critic_lr: 1.0e-5
env:
  duration: 10.0    # simulated seconds per episode (DeepMind's 1000 steps of 0.01 s)
