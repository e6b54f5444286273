"""The command-line tools, one module per command; each has its script in the package's scripts/."""
