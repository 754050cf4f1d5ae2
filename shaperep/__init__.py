"""shaperep: spectral shape representation with Laplace–Beltrami bases of several metrics.

The numerical core (meshes, operators, curvature, eigenbases, projection, α search) lives in
this package; the metrics themselves are plug-ins in the top-level ``methods`` package.
"""

from shaperep.errors import ShapeRepError

__all__ = ["ShapeRepError", "__version__"]
__version__ = "0.1.0"
