# acnoise: run settings flat at the top; groups hold what users swap and compare.
defaults:
  - task: cartpole
  - policy: autocorrelated
  - algo: actor_critic
  - profile: quick
  - experiment: null
  - override hydra/job_logging: disabled  # runs keep their own logs in the results store
  - _self_

dt: null            # control step δ' in seconds; null = the task's reference δ
seed: 0             # the first seed; a run uses seed, seed+1, ..., seed+seeds-1
seeds: 10           # how many seeds, or an explicit list such as seeds=[0,3,7]
episodes: null      # training budget per seed; null = the profile's budget for this task
results_dir: results
device: cpu         # where ACER's networks and memory live: cpu, cuda or cuda:N (actor_critic: cpu)
arm: null           # with experiment=...: train that arm (its overrides applied), e.g. arm=white
curve_statistic: mean  # Fig. 3 curves across seeds: mean or iqm (interquartile mean)
curve_x: episode       # Fig. 3 x-axis: episode (as the paper) or sim_time_s
batch_size: null    # seeds stepped together in one process; null = all of them
eval_episodes: 10   # after training, episodes per seed of the policy mean without noise (eval.csv)
logger: none        # also log each episode elsewhere: none or tensorboard (<seed dir>/tensorboard)
progress_every_s: 60  # off a terminal (CI, SLURM .out): a progress line per arm this often

# Hydra itself writes nothing of its own beside the results (no outputs/ folders).
hydra:
  run:
    dir: ${results_dir}
  sweep:             # multirun bookkeeping (and submitit's logs) out of the way of the runs
    dir: ${results_dir}/.hydra/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  output_subdir: null
checkpoint_every: 20000  # batch steps between checkpoints (0: none); resume continues from the last
checkpoint_seconds: 60   # ... but at most one per this many seconds (ACER's carry its replay memory)
