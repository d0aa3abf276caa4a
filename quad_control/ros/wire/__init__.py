"""The wire-level speed-ups of the lockstep loop (placeholder docstring, replaced in the next commit)."""
