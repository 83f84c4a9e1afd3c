"""Gymnasium environments (registered in :mod:`tlsim`)."""
