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
  # Not the thesis's. Study 1's two levels over all four signals plus four small levels (5 tilings at
  # resolution 6 each) over the learned joint's angle alone and with each other signal (resolution 1 leaves
  # a signal out), hashed to 8192: m = 71. A shorter horizon, gamma 0.8 (study 1: 0.96). The actor's step
  # alpha_mu 0.16 (a numerator over m: 5.7x study 1's per active feature) decays with the update count:
  # update n uses tau / (tau + n) of it, tau = 5000 updates (3.3 simulated minutes). The critic's alpha_v
  # 0.8 (5x alpha_mu, study 1's ratio) stays constant. Lambda and sigma are study 1's. Why: the small
  # levels generalize over the signals they leave out, so the wrist learns from fewer visits; the shorter
  # horizon makes the critic's TD errors less noisy early on; the actor's large, quickly decaying step
  # learns early and then settles, while the constant critic keeps scoring the settling policy (with the
  # critic decaying too, the quick decay did not help). Measured over 20 seeds on three subjects in
  # docs/results.md ("The fast preset"): at 20 simulated minutes its median held-out error is at or below
  # study 1's 45-minute error on all 9 joint-subject pairs; at 45 minutes it is below on 8 and level on one.
  description: "Study 1's levels + 4 joint-subset levels (m = 71), gamma 0.8, a large decaying actor step"
  tiles:
    num_signals: 4
    levels:
      - {tilings: 25, resolution: 4}
      - {tilings: 25, resolution: 8}
      - {tilings: 5, resolution: [1, 1, 1, 6]}
      - {tilings: 5, resolution: [6, 1, 1, 6]}
      - {tilings: 5, resolution: [1, 6, 1, 6]}
      - {tilings: 5, resolution: [1, 1, 6, 6]}
    history: 1
    memory_size: 8192
    hash_seed: 1
    offsets: uniform
    bias: true
  acrl:
    alpha_v: 0.8
    alpha_mu: 0.16
    alpha_sigma_over_alpha_mu: 0.25
    gamma: 0.8
    lambda: 0.7
    sigma_c: 1.0
    sigma_min: 0.01
    sigma_max: 1000.0
    trace_cutoff: 1.0e-6
    trace_cull_interval: 8
    step_decay_updates: 5000
    step_decay_floor: 0.0
    step_decay_critic: false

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
