"""Shared fixtures: the paper's example domains and a few real polygons."""
