"""Spectral: eigenbases of (stiffness, mass) pairs, projections and error measures, and the α
search. Takes matrices and meshes as arguments; knows nothing of methods, configs or files
beyond the basis's own ``.npz``."""
