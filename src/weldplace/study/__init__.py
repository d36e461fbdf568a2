"""Runs and studies: one optimisation, many seeds × methods, statistics."""
