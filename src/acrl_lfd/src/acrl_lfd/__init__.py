"""Learning from demonstration for the Bento Arm: tile coding, ACRL, TD(lambda) GVFs and the LfD phases."""
