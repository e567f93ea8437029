"""The slab: plate and foundation (:mod:`.plate`) and its modal bases (:mod:`.basis`)."""

from pavedyn.slab.basis import SineBasis
from pavedyn.slab.plate import Foundation, Plate, radius_of_relative_stiffness

__all__ = ["Foundation", "Plate", "SineBasis", "radius_of_relative_stiffness"]
