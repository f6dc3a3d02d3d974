# Any gymnasium MuJoCo env with continuous (Box) actions: task=gym task.env_id=Hopper-v5
# task.reference.dt=0.008. δ = frame_skip × the model's physics timestep, so dt must be a
# whole multiple of it. The policy acts in [−1, 1] per action, mapped affinely onto the
# env's action box; rewards × dt/reference.dt (eq. 30); inputs as the env gives them, unless
# task.obs_scale lists a factor per input.
name: gym
env_id: null        # required: a registered gymnasium MuJoCo env id, e.g. Hopper-v5
reference:
  dt: null          # required: the δ these values are meant for (e.g. the env's own step)
  # Not tuned for any env: the half_cheetah preset's values (the paper's MuJoCo row, σ on
  # actions in [−1, 1]), as a starting point the same rule rescales to any dt.
  sigma: 0.5
  M: 1
  gamma: 0.99
  lam: 0.9
  actor_lr: 1.0e-4
  critic_lr: 1.0e-3
env:
  duration: null    # simulated seconds per episode; null = the env's own step limit × reference.dt
obs_scale: null
explained:          # printed by `acnoise config`: how the env meets the policy
  inputs: the env's observation × obs_scale per input (null = unscaled)
  actions: the policy's [−1, 1] per action, mapped affinely onto the env's action box
  rewards: the env's reward × effective.reward_factor = dt / reference.dt (eq. 30)
  step: dt = frame_skip × the model's physics timestep (a whole multiple of it)
