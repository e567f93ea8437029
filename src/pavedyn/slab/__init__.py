"""The slab: plate and foundation (:mod:`.plate`), loads (:mod:`.loads`), its modal bases (:mod:`.basis`,
:mod:`.free_edge`, chosen by edge condition with :func:`make_basis`) and its stresses (:mod:`.stress`)."""

from pavedyn.slab.basis import SineBasis
from pavedyn.slab.free_edge import FreeEdgeBasis
from pavedyn.slab.loads import Load, contact_patch
from pavedyn.slab.plate import Foundation, Plate, radius_of_relative_stiffness
from pavedyn.slab.protocol import EDGE_CONDITIONS, ModalBasis, make_basis

__all__ = [
    "EDGE_CONDITIONS",
    "Foundation",
    "FreeEdgeBasis",
    "Load",
    "ModalBasis",
    "Plate",
    "SineBasis",
    "contact_patch",
    "make_basis",
    "radius_of_relative_stiffness",
]
