# Ornstein–Uhlenbeck noise (DDPG's), rate theta in 1/s, sampled exactly at each dt.
name: ou
kind: ou
theta: 2.0          # mean-reversion rate (1/s): autocorrelation e^{−θt}, so τ = δ Σ_k ρ_k ≈ 2/θ = 1 s
noise_rule: none    # nothing rescaled with dt: θ is already in 1/s
round_M: false      # moving-average noise only
match_power: true   # σ chosen so the power equals the reference setup's σ²δM
sigma: null         # null = from match_power; a value here is used as it is
M: null             # not used by this kind
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
