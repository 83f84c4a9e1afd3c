"""Benchmarks: ``python -m tlsim.bench traffic --json PATH`` (more targets join as the stack grows)."""
