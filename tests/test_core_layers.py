"""Issue 11, point 8 (the core's share): the integrators build and keep the coupled system's arrays (the
layers' imports themselves: tests/test_layers.py)."""


def test_the_arrays_are_built_once_per_system_and_not_shipped_in_a_copy() -> None:
    from dataclasses import replace

    from conftest import PAPER_FOUNDATION, PAPER_PLATE, TATRA_ASSUMED
    from pavedyn.coupling import CoupledSystem
    from pavedyn.integrators.arrays import slab_arrays, vehicle_arrays
    from pavedyn.slab import SineBasis
    from pavedyn.vehicles import tatra815

    basis = SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 2, 2)
    system = CoupledSystem(tatra815(TATRA_ASSUMED).assemble(), basis, 1.2)
    assert slab_arrays(system) is slab_arrays(system)
    assert vehicle_arrays(system) is vehicle_arrays(system)
    copy = replace(system)
    assert "slab_arrays" not in copy.__dict__ and "vehicle_arrays" not in copy.__dict__
