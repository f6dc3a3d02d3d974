# Actor-Critic with Experience Replay (paper Sec. V-B; Wawrzyński 2009), run as its authors
# run it. Where a default is the authors', it is that of their public code (lychanl/acerac,
# acer/algos/acer.py and base.py, and the parameters.json of their published runs); every
# default and its source: docs/algorithms.md.
name: acer
gamma: null         # null = derived from the task's reference setup (eq. 28)
lam: null           # null = derived (eq. 29); with geometric windows it sets their lengths
actor_lr: null      # null = derived (eq. 31); used as Adam's step size
critic_lr: null     # null = derived (eq. 31); used as Adam's step size
hidden: 40          # tanh units in the actor's and the critic's hidden layer (authors: 2 × 256)
memory: 100000      # replay memory per seed, in steps (must hold at least one window; authors: 10⁶)
updates_per_step: 1      # updates per env step; a fraction x: one every 1/x steps (authors' c: 1)
batch_windows: 256       # windows per update and seed (authors' batches_per_env: 256)
window_lengths: geometric  # geometric: Geometric(1 − λ) + 1 steps (authors'); fixed: `window`
window: 50          # most steps per window (geometric lengths are capped here; λ 0.9: 0.6 % are)
# b: the product of density ratios along a window, start included, is cut at b (authors' b:
# 2 in their published runs, 3 in their code's default); soft: b·tanh(Π/b), as ACERAC cuts.
truncation: 2.0
truncation_kind: hard
optimizer: adam     # adam: Adam's steps (authors'; β1 0.9, β2 0.999); sgd: plain steps β·direction
bound_penalty: 0.001  # weight of Σ max(0, |g| − bound)² in the actor's loss (authors' actor_beta_penalty)
learning_starts: 1000  # env steps stored before the first update (authors' learning_starts)
# marginal: the density of a_t is N(g(s_t), σ²I) whatever the noise (the paper's, Sec. III-B).
# conditional: the law of a window's actions given the noise state before it; the critic
# also reads that state (docs/conditional.md). White noise: no change.
density: marginal
# Under the conditional density, the actor also follows γ ∂V(s', z')/∂g, the next noise
# state's dependence on the mean, as the critic estimates it. false drops it: an ablation,
# biased (docs/conditional.md); no effect under the marginal density or white noise.
pathwise: true
# state: the conditional score given the noise state, with the pathwise term; history:
# given the episode so far, no pathwise term (ar1, ou: through the window start's
# re-estimated state; moving_average: through the trace that each step stores;
# docs/conditional.md). auto: history under ar1 and ou noise, else state (why:
# docs/algorithms.md); `acnoise config` shows which a run gets.
score: auto
actor_out_init: 0.1      # actor's output weights ~ U(±x/√H); 0: g(s) = 0 at the start
actor_warmup_steps: 0    # only the critic learns for the first N stored steps (0: none)
