# Tilings over subsets of the four signals (emg, elbow angle, elbow velocity, joint angle) on study 1
# with the step sizes and schedule of the earlier `fast` candidate (alpha_mu 0.08, alpha_v 0.4, decaying
# with tau = 10000 updates): docs/results.md, "The fast preset", earlier candidates.
# A resolution of 1 makes a level ignore that signal; every level includes the learned joint's angle.
# m (active features) is the sum of the tilings + the bias. Run with, e.g.:
#   sweep docs/sweeps/subset_tilings.yaml --config ckpt.yaml --train S_train.bag --test S_test.bag \
#       --workers 1 --out out/subsets_S
preset: study1
parameters:
  tiles.levels:
    # subsets A (m = 51): joint alone, joint x each other signal, joint x each pair, all four
    - - {tilings: 8, resolution: [1, 1, 1, 6]}
      - {tilings: 8, resolution: [5, 1, 1, 5]}
      - {tilings: 8, resolution: [1, 5, 1, 5]}
      - {tilings: 8, resolution: [1, 1, 5, 5]}
      - {tilings: 4, resolution: [4, 4, 1, 4]}
      - {tilings: 4, resolution: [4, 1, 4, 4]}
      - {tilings: 4, resolution: [1, 4, 4, 4]}
      - {tilings: 6, resolution: 4}
    # subsets B (m = 51): joint alone and joint x each other signal only
    - - {tilings: 11, resolution: [1, 1, 1, 6]}
      - {tilings: 13, resolution: [5, 1, 1, 5]}
      - {tilings: 13, resolution: [1, 5, 1, 5]}
      - {tilings: 13, resolution: [1, 1, 5, 5]}
    # subsets C (m = 51): A at resolutions 3-4
    - - {tilings: 8, resolution: [1, 1, 1, 4]}
      - {tilings: 8, resolution: [4, 1, 1, 4]}
      - {tilings: 8, resolution: [1, 4, 1, 4]}
      - {tilings: 8, resolution: [1, 1, 4, 4]}
      - {tilings: 4, resolution: [3, 3, 1, 3]}
      - {tilings: 4, resolution: [3, 1, 3, 3]}
      - {tilings: 4, resolution: [1, 3, 3, 3]}
      - {tilings: 6, resolution: 3}
    # subsets D (m = 101): A with twice the tilings
    - - {tilings: 16, resolution: [1, 1, 1, 6]}
      - {tilings: 16, resolution: [5, 1, 1, 5]}
      - {tilings: 16, resolution: [1, 5, 1, 5]}
      - {tilings: 16, resolution: [1, 1, 5, 5]}
      - {tilings: 8, resolution: [4, 4, 1, 4]}
      - {tilings: 8, resolution: [4, 1, 4, 4]}
      - {tilings: 8, resolution: [1, 4, 4, 4]}
      - {tilings: 12, resolution: 4}
    # study 1 + A (m = 101): study 1's two levels over all four signals, plus A's levels
    - - {tilings: 25, resolution: 4}
      - {tilings: 25, resolution: 8}
      - {tilings: 8, resolution: [1, 1, 1, 6]}
      - {tilings: 8, resolution: [5, 1, 1, 5]}
      - {tilings: 8, resolution: [1, 5, 1, 5]}
      - {tilings: 8, resolution: [1, 1, 5, 5]}
      - {tilings: 4, resolution: [4, 4, 1, 4]}
      - {tilings: 4, resolution: [4, 1, 4, 4]}
      - {tilings: 4, resolution: [1, 4, 4, 4]}
      - {tilings: 6, resolution: 4}
    # subsets E (m = 52): fewer subset tilings (3-4) plus all four signals at 4 and 8
    - - {tilings: 5, resolution: [1, 1, 1, 4]}
      - {tilings: 5, resolution: [4, 1, 1, 4]}
      - {tilings: 5, resolution: [1, 4, 1, 4]}
      - {tilings: 5, resolution: [1, 1, 4, 4]}
      - {tilings: 3, resolution: [3, 3, 1, 3]}
      - {tilings: 3, resolution: [3, 1, 3, 3]}
      - {tilings: 3, resolution: [1, 3, 3, 3]}
      - {tilings: 10, resolution: 4}
      - {tilings: 12, resolution: 8}
    # study 1 coarser (m = 51): all four signals at 3 and 6
    - - {tilings: 25, resolution: 3}
      - {tilings: 25, resolution: 6}
    # subsets F (m = 52): E's subsets at 4-6 plus all four signals at 4 and 8
    - - {tilings: 6, resolution: [1, 1, 1, 6]}
      - {tilings: 6, resolution: [5, 1, 1, 5]}
      - {tilings: 6, resolution: [1, 5, 1, 5]}
      - {tilings: 6, resolution: [1, 1, 5, 5]}
      - {tilings: 3, resolution: [4, 4, 1, 4]}
      - {tilings: 3, resolution: [4, 1, 4, 4]}
      - {tilings: 3, resolution: [1, 4, 4, 4]}
      - {tilings: 8, resolution: 4}
      - {tilings: 10, resolution: 8}
    # subsets G (m = 52): joint alone, joint x each other signal, all four signals at 4 and 8
    - - {tilings: 5, resolution: [1, 1, 1, 4]}
      - {tilings: 5, resolution: [4, 1, 1, 4]}
      - {tilings: 5, resolution: [1, 4, 1, 4]}
      - {tilings: 5, resolution: [1, 1, 4, 4]}
      - {tilings: 12, resolution: 4}
      - {tilings: 19, resolution: 8}
  tiles.memory_size: [8192]
  acrl.alpha_mu: [0.08]
  acrl.alpha_v: [0.4]
  acrl.step_decay_updates: [10000]
seeds: 5
batch: 5
minutes: 20
