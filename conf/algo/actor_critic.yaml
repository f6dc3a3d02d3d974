# Classic actor-critic with eligibility traces (paper Sec. V-C; Wawrzyński 2009).
# What each option does and why its default: docs/algorithms.md.
name: actor_critic
gamma: null         # null = derived from the task's reference setup (eq. 28)
lam: null           # null = derived (eq. 29)
actor_lr: null      # null = derived (eq. 31)
critic_lr: null     # null = derived (eq. 31)
hidden: 40          # tanh units in the actor's and the critic's hidden layer
squash_mean: false  # true: g = F·tanh(z/F) inside the actuator range ±F (saturates: a trap)
# With squash_mean false: a step of pullback·β^θ pulls a mean outside ±F back towards it
# (out there every action clips to the same force, and the score carries no signal).
pullback: 1.0
# marginal: the density of a_t is N(g(s_t), σ²I) whatever the noise (the paper's, Sec. III-B).
# conditional: its law given the noise's state, which the critic also reads
# (docs/conditional.md). White noise: no change.
density: marginal
pathwise: true      # false drops the conditional density's pathwise term (conf/algo/acer.yaml)
# Under the conditional density, the actor's score: state, that of a_t given the noise state
# (with the pathwise term); history, that of a_t given the episode so far, the noise state
# as the current weights recover it: exact without the critic's slope, no pathwise term
# (docs/conditional.md).
score: state
