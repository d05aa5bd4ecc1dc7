"""Benchmarks of pathstop (not tests): `make bench` runs them."""
