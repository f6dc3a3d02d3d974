# Any DeepMind Control Suite task: task=dmc task.domain=walker task.task=run
# task.reference.dt=0.025. δ is dm_control's control timestep (a whole multiple of the
# domain's physics step). Actions are the suite's own (in [−1, 1] for its tasks); rewards
# (in [0, 1] per step) × dt/reference.dt (eq. 30); the observation dict is flattened.
name: dmc
domain: null        # required, e.g. walker
task: null          # required, e.g. run
reference:
  dt: null          # required: the δ these values are meant for (e.g. the domain's own)
  # Not tuned for any task: the half_cheetah preset's values, as for task=gym.
  sigma: 0.5
  M: 1
  gamma: 0.99
  lam: 0.9
  actor_lr: 1.0e-4
  critic_lr: 1.0e-3
env:
  duration: 10.0    # simulated seconds per episode (the suite's 1000 steps of 0.01 s)
obs_scale: null
explained:          # printed by `acnoise config`: how the env meets the policy
  inputs: the suite's observation dict, flattened, × obs_scale per input (null = unscaled)
  actions: the suite's own action range ([−1, 1] for its tasks), clipped to it
  rewards: the suite's reward (in [0, 1]) × effective.reward_factor = dt / reference.dt (eq. 30)
  step: dt = the control timestep, a whole multiple of the domain's physics step
