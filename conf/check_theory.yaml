# `acnoise check-theory`: the paper's formulas against simulation.
seed: 0
noise_envs: 20000      # independent rows per noise estimate (CI half-width ∝ 1/√n)
noise_dt: 0.05         # δ at which the power of each kind is checked
cartpole_envs: 3000    # Cart-Pole copies per conditional-variance estimate
horizon_s: 1.0         # Δ in V[s(τ+Δ) | s(τ)] (eq. 16), seconds
dts: [0.1, 0.05, 0.02, 0.01]
correlation_time_s: 0.2  # τ of the noise-in-seconds checks (MA, AR(1), OU at every dt)
reference_dt: 0.1      # δ whose M = 1 is scaled (eq. 32) to the others
sigma: 2.0             # the paper's Cart-Pole σ
results_dir: results
