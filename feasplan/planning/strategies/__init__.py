"""Plans made of several motions: through the self-motion (``a = 0``), through the nearest
singular configuration (near-singular starts), and escapes."""
