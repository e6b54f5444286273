# Learning presets (tile coder + learner parameters) from the thesis's two studies and its GVFs.
# Loaded with acrl_lfd.learning.presets.load_preset(name), which checks the whole file against
# acrl_lfd.schemas. Step sizes are numerators: the code divides them by the number of active features m
# of the preset's tile coder (m = tilings x history + 1 bias).
#
# tiles:   num_signals      normalized input signals per learner (each in [0, 1], clamped)
#          levels           one entry per resolution level: tilings, and resolution (int, or one per signal)
#          history          how many of the latest observations are coded (each lag has its own tiles)
#          memory_size      hash slots (null: tile ids used unhashed); the bias has its own extra slot
#          hash_seed        seed of the deterministic hash (stored with every policy)
#          offsets          uniform (RLPark) or asymmetric (tiles3's 1, 3, 5, ... displacement)
#          bias             add the always-active bias feature
# acrl:    alpha_v, alpha_mu            critic and mean step sizes, times m
#          alpha_sigma_over_alpha_mu    alpha_sigma = this x alpha_mu
#          gamma, lambda                discount and trace decay per update
#          sigma_c                      deviation of a fresh policy
#          sigma_min                    floor on sigma (the thesis's 0.01)
#          sigma_max                    numerical ceiling on sigma (guards exp() against overflow only)
#          trace_cutoff                 traces below this magnitude are dropped
#          trace_cull_interval          ... every this many updates (they are then smaller still)
#          step_decay_updates           optional step-size schedule: update n (0 first) uses the step sizes
#                                       x (f + (1 - f) tau / (tau + n)) with tau this; absent/null: constant
#          step_decay_floor             f, the fraction the step sizes decay to (default 0)
#          step_decay_critic            whether alpha_v decays too (default true; the actor's always do)
# td:      alpha (times m), gamma, lambda, trace_cutoff, trace_cull_interval, true_online

study1:
  description: "Study 1 (able-bodied): 25 tilings at resolutions 4 and 8 over 4 signals, hashed to 2048 + bias"
  tiles:
    num_signals: 4
    levels:
      - {tilings: 25, resolution: 4}
      - {tilings: 25, resolution: 8}
    history: 1
    memory_size: 2048
    hash_seed: 1
    offsets: uniform
    bias: true
  acrl:
    alpha_v: 0.1
    alpha_mu: 0.02
    alpha_sigma_over_alpha_mu: 0.25
    gamma: 0.96
    lambda: 0.7
    sigma_c: 1.0
    sigma_min: 0.01
    sigma_max: 1000.0
    trace_cutoff: 1.0e-6
    trace_cull_interval: 8

study2:
  description: "Study 2 (amputee): last 5 observations x 64 tilings at 10x4x8x12 + bias, unhashed"
  tiles:
    num_signals: 4
    levels:
      - {tilings: 64, resolution: [10, 4, 8, 12]}
    history: 5
    memory_size: null
    hash_seed: 1
    offsets: uniform
    bias: true
  acrl:
    alpha_v: 0.1
    alpha_mu: 0.01
    alpha_sigma_over_alpha_mu: 0.5
    gamma: 0.99
    lambda: 0.7
    sigma_c: 1.0
    sigma_min: 0.01
    sigma_max: 1000.0
    trace_cutoff: 1.0e-6
    trace_cull_interval: 8

fast:
  # Study 1's representation (the same tiles, hash and m = 51) with four times the actor's step size and
  # four times the critic's (alpha_mu 0.08, alpha_v 0.4, numerators over m; study 1: 0.02 and 0.1), both
  # decaying with the learner's update count: update n uses tau / (tau + n) of them, tau = 10000 updates
  # (6.7 simulated minutes at the 40 ms period), so the actor's step is study 1's at 30000 updates
  # (20 minutes) and half of it at 45 minutes. Why: every constant setting learns fast early and then
  # jitters on the error floor the subject's variation leaves, the larger steps more; the decay keeps the
  # early speed and settles the mean on the floor. The critic stays faster than the actor (a fast actor
  # with a slow critic drifts). Everything else (gamma, lambda, sigma) is study 1's. Measured in
  # docs/results.md ("The fast preset"): ahead of study 1 at 5 and 10 simulated minutes on every subject,
  # level with it at 20, and within 0.005 rad of it per joint at 45; it does not reach study 1's
  # 45-minute error by 20 minutes on every joint (nothing tried did). Levels over subsets of the signals
  # (docs/sweeps/subset_tilings.yaml) with these step sizes were tried too: the best is ahead on the wrist
  # but 0.001-0.002 rad behind study 1 on the hand at 45 minutes and does not reach the goal either, so
  # the tiles stay study 1's.
  description: "Study 1's tiles, 4x its step sizes decaying as tau / (tau + n), tau = 10000 updates"
  tiles:
    num_signals: 4
    levels:
      - {tilings: 25, resolution: 4}
      - {tilings: 25, resolution: 8}
    history: 1
    memory_size: 2048
    hash_seed: 1
    offsets: uniform
    bias: true
  acrl:
    alpha_v: 0.4
    alpha_mu: 0.08
    alpha_sigma_over_alpha_mu: 0.25
    gamma: 0.96
    lambda: 0.7
    sigma_c: 1.0
    sigma_min: 0.01
    sigma_max: 1000.0
    trace_cutoff: 1.0e-6
    trace_cull_interval: 8
    step_decay_updates: 10000
    step_decay_floor: 0.0
    step_decay_critic: true

gvf:
  description: "GVFs: 32 tilings at resolution 10 over 4 signals, hashed to 8192 + bias"
  tiles:
    num_signals: 4
    levels:
      - {tilings: 32, resolution: 10}
    history: 1
    memory_size: 8192
    hash_seed: 1
    offsets: uniform
    bias: true
  td:
    alpha: 0.1
    gamma: 0.99
    lambda: 0.7
    trace_cutoff: 1.0e-6
    trace_cull_interval: 8
    true_online: false
