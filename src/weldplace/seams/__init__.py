"""Weld seams: the seam type, built-in seams and CSV import."""
