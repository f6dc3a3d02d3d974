# Colored (power-law) noise, spectrum ∝ 1/f^beta; beta = 1 is pink noise.
name: pink
kind: colored
beta: 1.0           # spectral exponent: 0 white, 1 pink, 2 red (Brownian)
horizon: 1024       # steps per independently generated chunk
noise_rule: none    # nothing rescaled with dt
round_M: false      # moving-average noise only
match_power: true   # σ chosen so the power equals the reference setup's σ²δM
sigma: null         # null = from match_power; a value here is used as it is
M: null             # not used by this kind
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
