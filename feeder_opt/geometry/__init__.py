"""Geometry: angles on the circle and the part polygon."""
