"""The slab: plate and foundation (:mod:`.plate`), loads (:mod:`.loads`), its modal bases (:mod:`.basis`,
:mod:`.free_edge`, chosen by edge condition with :func:`make_basis`) and its stresses (:mod:`.stress`).

The names are imported on first use (PEP 562): the free-edge basis needs scipy, a simply supported
slab does not.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pavedyn._lazy import lazy_names

if TYPE_CHECKING:
    from pavedyn.slab.basis import SineBasis
    from pavedyn.slab.free_edge import FreeEdgeBasis
    from pavedyn.slab.loads import Load, contact_patch
    from pavedyn.slab.plate import Foundation, Plate, radius_of_relative_stiffness
    from pavedyn.slab.protocol import EDGE_CONDITIONS, ModalBasis, make_basis

_MODULE_OF = {
    "EDGE_CONDITIONS": "protocol",
    "Foundation": "plate",
    "FreeEdgeBasis": "free_edge",
    "Load": "loads",
    "ModalBasis": "protocol",
    "Plate": "plate",
    "SineBasis": "basis",
    "contact_patch": "loads",
    "make_basis": "protocol",
    "radius_of_relative_stiffness": "plate",
}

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


__getattr__, __dir__ = lazy_names(__name__, _MODULE_OF, __all__)
