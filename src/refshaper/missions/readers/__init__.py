"""Readers of the missions' input formats, one module per format."""
