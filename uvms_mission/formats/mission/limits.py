"""The bounds on the work and memory a mission file may ask for (checked when it is validated)."""

DEFAULT_MAX_STEPS = 10_000_000  # steps a mission may take (duration / dt); uvms --max-steps
MAX_LOGGED_ROWS = 1_000_000  # rows of results.csv (steps / log_every), which bound a run's memory
