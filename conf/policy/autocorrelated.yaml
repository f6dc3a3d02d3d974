# The paper's policy: a_t = g(s_t) + ξ_t, ξ a moving average of M Gaussians (eq. 3–5).
name: autocorrelated
kind: moving_average
noise_rule: M       # at another dt keep the power through M' = Mδ/δ' (eq. 32)
round_M: false      # true: round a non-integer M' instead of rejecting the dt
match_power: false  # true: choose σ so the power equals the reference setup's
sigma: null         # null = derived from the task's reference setup
M: null             # null = derived (eq. 32)
correlation_time_s: null  # τ = δ Σ_k ρ_k in seconds: sets M (moving average), alpha (ar1), theta (ou) at any dt
power: null         # P_ξ per dimension = σ²τ: sets σ at any dt (instead of sigma)
