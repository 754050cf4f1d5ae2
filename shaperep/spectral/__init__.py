"""Spectral: matrices → eigenpairs, projections and measures — eigenbases of (stiffness, mass)
pairs, projections and error measures, the α search, bases built from eigenpairs or data under
the mass (OFP, the pose family) and the rate–distortion measures. Takes matrices and meshes as
arguments; knows nothing of methods, configs or files beyond the basis's own ``.npz``, nor of
the fitted methods' layer built on it (:mod:`shaperep.fitting`)."""
