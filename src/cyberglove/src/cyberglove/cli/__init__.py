"""The package's command-line tools, one module each, each with its script in scripts/."""
