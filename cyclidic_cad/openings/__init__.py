"""n-sided openings around irregular vertices (work in progress)."""
