# Colored (power-law) noise, spectrum ∝ 1/f^beta; beta = 1 is pink noise.
name: pink
kind: colored
beta: 1.0
horizon: 1024       # steps per independently generated chunk
noise_rule: none
round_M: false
match_power: true
sigma: null
M: null
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
