# Ornstein–Uhlenbeck noise (DDPG's), rate theta in 1/s, sampled exactly at each dt.
name: ou
kind: ou
theta: 2.0          # mean-reversion rate (1/s); correlation time 1/theta seconds
noise_rule: none
round_M: false
match_power: true   # σ chosen so the power equals the reference setup's σ²δM
sigma: null
M: null
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
