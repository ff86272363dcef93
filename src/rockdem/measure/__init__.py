"""Measurements on a running System: stresses, strains, gauges."""
