# Actor-Critic with Experience Replay (paper Sec. V-B; Wawrzyński 2009).
name: acer
gamma: null         # null = derived from the task's reference setup (eq. 28)
lam: null           # null = derived (eq. 29)
actor_lr: null      # null = derived (eq. 31)
critic_lr: null     # null = derived (eq. 31)
hidden: 40          # tanh units in the actor's and the critic's hidden layer
memory: 100000      # replay memory per seed, in steps
window: 10          # steps followed from each sampled start (fewer at an episode's end)
# b in min(π/π_old, b). With b = 5 the products of up to 9 ratios in a window reached weights
# of ~6000 in one update and the Half-Cheetah policy mean blew up (σ 0.3: 1/σ² ≈ 11 makes the
# ratios leave 1 fast); b = 1 (as Retrace cuts its traces) kept every update bounded.
truncation: 1.0
updates_per_step: 1
squash_mean: false
pullback: 1.0       # as in actor_critic: pulls a mean outside the actuator range back
# true: the critic also reads the noise's state (its M − 1 past ζ) and the density is ξ's
# law given it, N(g(s), σ²/M); the actor still sees s only (acnoise_cli/conditioning.py).
# White noise: no change. Not the paper's: it treats every noise as white (Sec. III-B).
condition_on_noise: false
optimizer: sgd      # sgd: steps β ρ D ∇ as in the paper; adam: Adam's on the same directions (Fig. 3c)
# Tried on task=walker_gait (README); experiment=fig3c_gait uses the warm-up:
actor_out_init: 0.1      # actor's output weights ~ U(±x/√H); 0: g(s) = 0 at the start
actor_warmup_steps: 0    # only the critic learns for the first N stored steps
start_truncation: null   # own bound on ρ_i of the update; null = truncation
