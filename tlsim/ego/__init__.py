"""The ego vehicle: its path along the route and its longitudinal control."""
