"""Learning from demonstration offline: features, the demonstration mapping, bags and datasets, the
simulated joints, training runs, evaluation, policy files, reports and plots."""
