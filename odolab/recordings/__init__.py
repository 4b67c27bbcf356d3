"""Recorded robots: the OptiOdom log layout (read and write) and the datasets with their SHA-256 registry."""
