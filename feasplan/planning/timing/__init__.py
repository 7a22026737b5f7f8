"""Stage 3: the time law ``σ(t)`` of a joint path under joint limits (toppra; the jerk-limited
transcription; ruckig on straight joint lines)."""
