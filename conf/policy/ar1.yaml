# AR(1) noise as in ACERAC: ξ_t = α ξ_{t−1} + √(1−α²) ε_t, stationary std σ.
name: ar1
kind: ar1
alpha: 0.9          # per-step autocorrelation: τ = δ(1 + α)/(1 − α) = 19 δ
noise_rule: none    # nothing rescaled with dt (α is per step; correlation_time_s fixes τ in seconds)
round_M: false      # moving-average noise only
match_power: true   # σ chosen so the power equals the reference setup's σ²δM
sigma: null         # null = from match_power; a value here is used as it is
M: null             # not used by this kind
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
