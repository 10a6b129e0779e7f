"""Perception: what the scene's objects are and where, per frame: the RGB-D camera
front-end (depth segmentation), the geometry oracle, and recorded tracks files."""
