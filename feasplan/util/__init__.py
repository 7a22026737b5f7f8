"""Small helpers every layer shares: vector checks and short renderings, fast casadi calls."""
