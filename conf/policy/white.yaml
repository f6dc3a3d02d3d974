# The ordinary Gaussian policy: independent noise at every step (M = 1).
name: white
kind: white
noise_rule: none    # σ unchanged at another dt (power σ²δ shrinks); `sigma` keeps it: σ'² = σ²δ/δ'
round_M: false      # moving-average noise only
match_power: false  # true: choose σ so the power equals the reference setup's
sigma: null         # null = the task's reference σ
M: 1                # white noise is the moving average with M = 1 (eq. 4–5)
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
