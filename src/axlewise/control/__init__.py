"""Control: driver, force limiter and wheel-force allocation (study §3.3.2-3.3.3, chapter 4)."""
