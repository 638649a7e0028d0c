"""Generic Takagi–Sugeno fuzzy modelling and PDC control.

Imports nothing about any particular plant. :mod:`.region` (boxes),
:mod:`.sector` (sector nonlinearity), :mod:`.uncertainty` (norm-bounded
bounds and coverage), :mod:`.reduction` (frozen premises),
:mod:`.augment` (integral action) and :mod:`.lmi` (synthesis and checks).
"""

from .augment import augment_integral, augment_matrices, output_matrix
from .reduction import (
    ReducedModel,
    attach_frozen_uncertainty,
    centre_radius,
    reduce_premises,
)
from .region import OutsideRegionError, Region, vertex_bits
from .sector import (
    SectorModel,
    affine_coefficients,
    check_multiaffine,
    grid_bounds,
    search_bounds,
    sector_model,
    vertex_properties,
)
from .uncertainty import (
    Coverage,
    NormBounded,
    coverage,
    frozen_premise_uncertainty,
    uncertainty_residual,
)

__all__ = [
    "augment_integral",
    "augment_matrices",
    "output_matrix",
    "Region",
    "OutsideRegionError",
    "vertex_bits",
    "SectorModel",
    "sector_model",
    "check_multiaffine",
    "affine_coefficients",
    "search_bounds",
    "grid_bounds",
    "vertex_properties",
    "NormBounded",
    "Coverage",
    "coverage",
    "frozen_premise_uncertainty",
    "uncertainty_residual",
    "ReducedModel",
    "reduce_premises",
    "attach_frozen_uncertainty",
    "centre_radius",
]
