"""vmrheo: the sheared vertex model of epithelial tissue, from Python.

A CPython extension (vmrheo._core) over the vmrheo C library: Params,
Simulation, the protocols (steady_point, flow_curve, relax, sweep; the
rheometer's oscillate, creep, startup, step_strain, reversal), the constitutive
model (vmrheo.model) and its fits (vmrheo.fit). docs/python.md is the
reference.
"""
from ._core import Params, version, simd, cell_field_names  # noqa: F401
from ._sim import Simulation  # noqa: F401
from .protocols import steady_point, flow_curve, relax, sweep  # noqa: F401
from .protocols import oscillate, creep, startup, step_strain, reversal, hexagonal_shear_modulus  # noqa: F401
from . import model  # noqa: F401
from ._fit import fit, classify_curves  # noqa: F401
from . import io, plot  # noqa: F401

__version__ = version()
