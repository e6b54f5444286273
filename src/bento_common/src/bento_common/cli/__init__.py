"""bento_common's commands, one module each."""
