"""Controllers: pose-based tracking (eq. 14)."""
