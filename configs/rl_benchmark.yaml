# slip-bench rl-benchmark: every learner x seeds, trained for the same budget in hops, evaluated against TMM.
# Each learner NAME is trained with configs/NAME.yaml (ppo-residual -> ppo_residual.yaml).
rl_benchmark:
  learners: [ppo-residual, ppo-scratch, sac-residual]
  seeds: 5                     # per learner, from its ppo.seed (1000, 1001, ...)
  total_timesteps: 23040       # hops a run (one env step is one hop), every learner: the shipped model's budget
  eval_every_steps: 2048       # validation evaluations (the learning curves' points, the best-model choice)
  max_wall_time_s: 36000.0     # a safety net only: the budget is in hops
  profiles: [paper, ultra, braking]
  test_seeds: [0, 1, 2]
  bootstrap_samples: 2000      # rliable stratified bootstrap
  bootstrap_seed: 0
  backend: local               # local: processes here; ray: Ray tasks (ray_address for a cluster, private network)
  ray_address: null
  workers: 1                   # training runs at a time (each uses ppo.n_envs = 2 env processes), or Ray CPUs
  place_shipped: true          # evaluate the shipped ppo_residual.zip (hash-checked) on the same test episodes
  oracle_action_sets: [around-tmm, full]   # predictive-sampling on the same test episodes; the first is the headroom's reference

# --quick: a first try in minutes (the same code path, a small budget).
quick:
  learners: [ppo-residual, ppo-scratch]
  seeds: 2
  total_timesteps: 1024
  eval_every_steps: 256
  test_seeds: [0]
  bootstrap_samples: 1000
  oracle_action_sets: []       # the oracle's episodes take minutes each
