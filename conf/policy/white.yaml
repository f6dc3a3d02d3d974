# The ordinary Gaussian policy: independent noise at every step (M = 1).
name: white
kind: white
noise_rule: none    # σ unchanged at another dt (power σ²δ shrinks); `sigma` keeps it: σ'² = σ²δ/δ'
round_M: false
match_power: false
sigma: null
M: 1
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
