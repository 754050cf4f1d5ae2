"""Geometry: the mesh value, readers, validation and repairs, procedural shapes, curvature and
the discrete operators (stiffness and mass matrices). Depends on nothing else in shaperep but
:mod:`shaperep.errors`."""
