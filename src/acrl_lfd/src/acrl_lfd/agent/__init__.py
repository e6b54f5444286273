"""The agent's step between two learning updates: state features, the tile-coded learners' update and
command, the limit guard, and the policy files that carry learners between training and deployment."""
