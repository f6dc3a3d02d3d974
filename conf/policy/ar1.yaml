# AR(1) noise as in ACERAC: ξ_t = α ξ_{t−1} + √(1−α²) ε_t, stationary std σ.
name: ar1
kind: ar1
alpha: 0.9          # per-step autocorrelation
noise_rule: none
round_M: false
match_power: true
sigma: null
M: null
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
