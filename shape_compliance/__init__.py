"""Shape-based compliant control for articulated robots (Travers et al.)."""
