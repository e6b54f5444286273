"""The test package's own nodes, one module each; nodes/<name> calls their main()."""
