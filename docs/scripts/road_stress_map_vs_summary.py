"""Each slab's peak stress map against its ``sigma_max_MPa_s<s>`` (docs/road.md, "Fields and the stress
map"): the summary searches a slab at two instants (that of the largest stress under a wheel and that
of the largest where the wheel paths meet its transverse edges), the map at every stored instant.
Three dowelled slabs of the bundled road ([8, 6] functions, a 40 × 30 reference, 0.25 m patches), a
quarter car at 72 km/h on the path y = 1.2 m, with point contact and with the patch in the dynamics;
for each slab the map's largest value on the default 5 cm lines relative to the summary's, where it is
and when (and where the wheel is then).

    .venv/bin/python docs/scripts/road_stress_map_vs_summary.py
"""

from __future__ import annotations

import numpy as np

from pavedyn.coupling import CoupledSystem
from pavedyn.slab import Foundation, Plate
from pavedyn.slab.joints import Dowels, Joint
from pavedyn.slab.road import Road, RoadBasis, RoadSlab
from pavedyn.stresses import StressOptions
from pavedyn.study import StudySpec, run_study
from pavedyn.vehicles import QuarterCarParams, quarter_car

PLATE = Plate(5.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
SLAB = RoadSlab(PLATE, Foundation(171.8e6), (8, 6))
JOINT = Joint(0.0, Dowels(0.032, 0.3, 200e9, 4.07e11))
QUARTER = quarter_car(QuarterCarParams(4000.0, 500.0, 3e5, 1e4, 1.6e6, 1e3)).assemble()
PATCH = (0.25, 0.25)
SPEC = StudySpec(
    (72.0,), dt=2.5e-4, integrator="modal", stresses=StressOptions(patch=PATCH, static_functions=(40, 30))
)


def main() -> None:
    basis = RoadBasis(Road((SLAB,) * 3, (JOINT,) * 2, (0.01,) * 2))
    for contact, patch in (("point", None), ("patch", PATCH)):
        result = run_study(CoupledSystem(QUARTER, basis, 1.2, patch), SPEC)
        p = result.passages[0]
        st = p.states
        assert st is not None
        peak = result.peak_stress_map()
        print(f"contact = {contact!r}")
        for s in range(1, 4):
            mine = peak.where(peak["slab"] == s)
            i, j = np.unravel_index(int(np.nanargmax(mine.values)), mine.shape)
            t = float(peak["t_peak"].values[i, j])
            x_axle = float(st.x[st.nearest(t), 0])
            want = p.summary[f"sigma_max_MPa_s{s}"]
            got = float(mine.values[i, j]) * 1e-6
            off = got / want - 1.0
            print(
                f"  slab {s}: map {got:.4f} MPa, sigma_max_MPa_s{s} {want:.4f} MPa ({off:+.2%}); "
                f"map's peak at x = {float(peak['x'][i]):.3f} m, y = {float(peak['y'][j]):.3f} m, "
                f"t = {t:.4f} s, the wheel at x = {x_axle:.3f} m"
            )


if __name__ == "__main__":
    main()
