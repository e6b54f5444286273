"""The Trigno base station's stand-in: the TCU's SDK server, its signal sources, faults and command line."""
