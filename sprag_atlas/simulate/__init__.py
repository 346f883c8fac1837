"""Nonlinear response: the friction law of Eq. 53, realisations and integrators."""
