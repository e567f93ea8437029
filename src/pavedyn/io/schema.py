"""The schema of a case file: its sections and keys, with their units, bounds, descriptions and
plausible ranges.

Each physical parameter is declared once (:class:`pavedyn.parameters.Param`): a vehicle's on its
parameter class (:mod:`pavedyn.vehicles.library`), the slab's, the foundation's and the study's here;
the section models are generated from the declarations (:func:`pydantic.create_model`). Validation's
error messages, docs/case-files.md's tables (tests/test_case_docs.py), ``pavedyn init`` and
``pavedyn presets --values`` read them from here. Reading a case and reporting its problems is
:mod:`pavedyn.io.case`'s; this module only declares.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Strict, Tag, create_model

from pavedyn.parameters import Param, Plausible, declared
from pavedyn.profiles.profile import DEFAULT_ENVELOPING_M
from pavedyn.study import speeds_range
from pavedyn.vehicles import (
    QuarterCarParams,
    Tatra815Params,
    VehicleModel,
    moving_force,
    quarter_car,
    tatra815,
)
from pavedyn.vehicles.library import SOURCE_TYRES
from pavedyn.vehicles.model import FrictionLaw
from pavedyn.vehicles.multibody import Body, Link, Multibody, Wheel, platoon

SECTIONS = ("vehicle", "slab", "foundation", "road", "study", "output")
REQUIRED_SECTIONS = ("vehicle", "slab", "foundation", "study")

MAX_SPEEDS = 10_000
"""Most speeds a study may have (a guard against a range with a step far too small)."""
MAX_MODES = 10_000
"""Most slab modes M·N (a guard: far more than any fixed step could resolve)."""


def _field(p: Param) -> Any:
    """A key's type and bounds from its declaration: a finite float within them, with its description
    and plausible range (which pydantic keeps in the field's metadata and does not validate)."""
    field = Field(gt=p.gt, ge=p.ge, lt=p.lt, allow_inf_nan=False, description=p.description)
    plausible = p.plausible_range
    return Annotated[float, field] if plausible is None else Annotated[float, field, plausible]


def _fields(params: type) -> dict[str, Any]:
    """The fields of a section, one per declared parameter of the dataclass ``params``."""
    return {name: _field(p) for name, p in declared(params).items()}


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


# ---------------------------------------------------------------------------------------------------
# [vehicle]: one section class per vehicle model of the package, derived from the declarations of its
# parameter class (pavedyn.vehicles.library) where it has one


class _VehicleSection(_Section):
    """What every vehicle section has besides its keys: the model's name, its dofs (``r0`` of a
    variant lists one value per dof), and the vehicle it builds."""

    model: str
    dof_names: ClassVar[tuple[str, ...]] = ()

    def build(self) -> VehicleModel:
        raise NotImplementedError

    @classmethod
    def dofs_of(cls, raw: Any) -> tuple[str, ...] | None:
        """The dof names of the vehicle a raw ``[vehicle]`` table describes (None: cannot tell)."""
        return cls.dof_names

    def _params(self, cls: type) -> dict[str, float]:
        return {name: getattr(self, name) for name in declared(cls)}


class _Tatra815(_VehicleSection):
    dof_names: ClassVar[tuple[str, ...]] = ("r1", "r2", "r3", "r4", "r5")

    def build(self) -> VehicleModel:
        return tatra815(Tatra815Params(**self._params(Tatra815Params)), friction_law=self.friction_law)

    if TYPE_CHECKING:  # a key of the generated section (below), typed here for the method above
        friction_law: FrictionLaw


class _QuarterCar(_VehicleSection):
    dof_names: ClassVar[tuple[str, ...]] = ("z_sprung", "z_unsprung")

    def build(self) -> VehicleModel:
        return quarter_car(QuarterCarParams(**self._params(QuarterCarParams)))


def _vehicle_fields(model: str, params: type, **extra: Any) -> dict[str, Any]:
    """The keys of a vehicle section: ``model``, one per declared parameter, then ``extra``."""
    return {"model": (Literal[model], Field(description="vehicle model")), **_fields(params), **extra}


Tatra815Section: type[_Tatra815] = create_model(
    "Tatra815Section",
    __base__=_Tatra815,
    __module__=__name__,
    __doc__="""``model = "tatra815"``: the paper's plane Tatra 815, its 8 DOF being 5 mass dofs r1..r5
    and 3 massless tyre contact points (axles 3, 4, 5; docs/model.md#vehicle).""",
    **_vehicle_fields(
        "tatra815",
        Tatra815Params,
        friction_law=(
            Literal["clip", "tanh"],
            Field(
                default="clip", description='friction law: "clip" (the paper\'s, default) or "tanh" (smooth)'
            ),
        ),
    ),
)

QuarterCarSection: type[_QuarterCar] = create_model(
    "QuarterCarSection",
    __base__=_QuarterCar,
    __module__=__name__,
    __doc__="""``model = "quarter_car"``: sprung and unsprung mass, suspension and tyre (2 dofs, axle 1).""",
    **_vehicle_fields("quarter_car", QuarterCarParams),
)


class MovingForceSection(_VehicleSection):
    """``model = "moving_force"``: a train of constant forces, no dynamics (no dofs; axles 1, 2, …)."""

    model: Literal["moving_force"] = Field(description="vehicle model")
    forces_N: Annotated[
        list[Annotated[float, Field(allow_inf_nan=False)]],
        Field(min_length=1, description="forces on the road, downwards positive [N]"),
        Plausible(
            1e3,
            1e6,
            "N",
            "axle loads of road vehicles: at most 115 kN per driving axle in the EU (Directive 96/53/EC)",
        ),
    ]
    offsets_m: Annotated[
        list[Annotated[float, Field(ge=0.0, allow_inf_nan=False)]],
        Field(min_length=1, description="distance of each force behind the first [m]; the first is 0"),
        Plausible(0.0, 50.0, "m", "road vehicles are at most 25.25 m long in the EU (Directive 96/53/EC)"),
    ]

    dof_names: ClassVar[tuple[str, ...]] = ()

    def build(self) -> VehicleModel:
        return moving_force(self.forces_N, self.offsets_m)


_Real = Annotated[float, Field(allow_inf_nan=False)]
_NonNegative = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
_Pair = Annotated[list[_Real], Field(min_length=2, max_length=2)]
_Name = Annotated[str, Field(min_length=1)]


def _pair(v: float | list[float]) -> tuple[float, float]:
    return (float(v[0]), float(v[1])) if isinstance(v, list) else (float(v), float(v))


_INERTIA_SOURCE = (
    "the paper's Tatra 815: Iy3 = 466 to Iy1 = 31 149 kg·m²; a laden semi-trailer about 5e5 kg·m²"
)
_MEMBER_SOURCE = (
    "suspensions 1e4–1e7 N/m (the paper's Tatra 815; Cebon 1999); a stiff link standing for a hinge "
    "(a fifth wheel, docs/vehicles.md#articulation) up to 1e9"
)


class BodySection(_Section):
    """``[[vehicle.bodies]]``: a rigid body of a multibody vehicle (docs/vehicles.md)."""

    name: _Name = Field(description="the body's name, unique")
    mass: Annotated[
        float,
        Field(gt=0.0, allow_inf_nan=False, description="mass [kg]"),
        Plausible(
            20.0,
            1e5,
            "kg",
            "road vehicles' bodies and axles: 40 kg (a car's wheel) to 30 t (a laden semi-trailer)",
        ),
    ]
    x: _Real = Field(
        default=0.0, description="centre of mass behind the vehicle's reference (first axle) [m]"
    )
    y: _Real = Field(default=0.0, description="lateral position of the centre of mass [m]")
    Iy: Annotated[
        _NonNegative,
        Field(description="pitch moment of inertia [kg·m²] (with pitch)"),
        Plausible(10.0, 1e7, "kg·m²", _INERTIA_SOURCE),
    ] = 0.0
    Ix: Annotated[
        _NonNegative,
        Field(description="roll moment of inertia [kg·m²] (with roll)"),
        Plausible(10.0, 1e7, "kg·m²", _INERTIA_SOURCE),
    ] = 0.0
    dofs: Annotated[
        list[Literal["heave", "pitch", "roll"]],
        Field(min_length=1, max_length=3, description='its motions among "heave", "pitch", "roll"'),
    ] = ["heave"]
    dof_names: Annotated[
        list[_Name] | None,
        Field(description="names of its dofs (r0, histories); omitted: <name>_heave, <name>_pitch, …"),
    ] = None

    def build(self) -> Body:
        names = None if self.dof_names is None else tuple(self.dof_names)
        return Body(self.name, self.mass, self.x, self.y, self.Iy, self.Ix, tuple(self.dofs), names)


class MemberSection(_Section):
    """``[[vehicle.members]]``: a spring, damper and friction between two bodies."""

    name: _Name = Field(description="the member's name")
    bodies: Annotated[
        list[_Name],
        Field(min_length=2, max_length=2, description="[upper, lower]: the bodies it connects"),
    ]
    k: Annotated[
        _NonNegative,
        Field(description="stiffness [N/m]"),
        Plausible(1e3, 1e9, "N/m", _MEMBER_SOURCE),
    ]
    b: _NonNegative = Field(default=0.0, description="viscous damping [N·s/m]")
    friction: _NonNegative = Field(default=0.0, description="friction force amplitude [N]")
    friction_velocity: Annotated[
        float, Field(gt=0.0, allow_inf_nan=False, description="regularisation velocity of the friction [m/s]")
    ] = 0.01
    x: Annotated[
        _Real | _Pair,
        Field(description="attachment along the vehicle [m]: one x for both ends, or [x_upper, x_lower]"),
    ] = 0.0
    y: Annotated[
        _Real | _Pair,
        Field(description="lateral attachment [m]: one y for both ends, or [y_upper, y_lower]"),
    ] = 0.0

    def build(self) -> Link:
        return Link(
            self.name,
            self.bodies[0],
            self.bodies[1],
            self.k,
            self.b,
            self.friction,
            self.friction_velocity,
            _pair(self.x),
            _pair(self.y),
        )


class WheelSection(_Section):
    """``[[vehicle.wheels]]``: a contact point with the road, its tyre hanging from a body."""

    name: _Name = Field(description="label in result columns (dF<name>_kN): letters, digits, _")
    x: _Real = Field(description="position behind the vehicle's reference [m]")
    y: _Real = Field(default=0.0, description="lateral position [m] (0: the plane model's wheel path)")
    body: _Name | None = Field(default=None, description="the body its tyre hangs from")
    kt: Annotated[
        float,
        Field(default=0.0, ge=0.0, allow_inf_nan=False, description="tyre stiffness [N/m]"),
        Plausible(1e5, 1e8, "N/m", SOURCE_TYRES),
    ] = 0.0
    ct: _NonNegative = Field(default=0.0, description="tyre damping [N·s/m]")
    load: Annotated[
        float | None, Field(gt=0.0, allow_inf_nan=False, description="prescribed load, no body [N]")
    ] = None
    patch: Annotated[
        list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]] | None,
        Field(min_length=2, max_length=2, description="contact rectangle [a, b] [m] (a along x)"),
    ] = None
    id: Annotated[int | None, Field(ge=1, description="contact point number; omitted: its place from 1")] = (
        None
    )

    def build(self) -> Wheel:
        patch = None if self.patch is None else (self.patch[0], self.patch[1])
        return Wheel(self.name, self.x, self.y, self.body, self.kt, self.ct, self.load, patch, self.id)


class MultibodySection(_VehicleSection):
    """``model = "multibody"``: any vehicle as bodies, members and wheels (docs/vehicles.md)."""

    model: Literal["multibody"] = Field(description="vehicle model")
    name: _Name = Field(default="multibody", description="the vehicle's name")
    bodies: list[BodySection] = Field(default=[], description="rigid bodies ([[vehicle.bodies]])")
    members: list[MemberSection] = Field(default=[], description="members between bodies")
    wheels: Annotated[list[WheelSection], Field(min_length=1, description="contact points with the road")]
    friction_law: Literal["clip", "tanh"] = Field(default="clip", description='"clip" or "tanh"')

    def build(self) -> VehicleModel:
        return Multibody(
            self.name,
            tuple(b.build() for b in self.bodies),
            tuple(m.build() for m in self.members),
            tuple(w.build() for w in self.wheels),
            self.friction_law,
        ).model()

    @classmethod
    def dofs_of(cls, raw: Any) -> tuple[str, ...] | None:
        try:
            bodies = [BodySection.model_validate(b) for b in raw.get("bodies", [])]
        except Exception:  # reported by the validation itself
            return None
        return tuple(n for b in bodies for n in b.build().names())


VEHICLE_TABLES: dict[str, type[_Section]] = {
    "bodies": BodySection,
    "members": MemberSection,
    "wheels": WheelSection,
}
"""The arrays of tables of ``model = "multibody"``: their keys declare plausible ranges too."""

VEHICLE_MODELS: dict[str, type[_VehicleSection]] = {
    "tatra815": Tatra815Section,
    "quarter_car": QuarterCarSection,
    "moving_force": MovingForceSection,
    "multibody": MultibodySection,
}
"""Every vehicle model of the package, by the name a case gives in ``vehicle.model``."""


PLATOON = "platoon"
"""The model of a case's ``[[vehicles]]``: :func:`pavedyn.io.case` turns the tables into one ``[vehicle]`` of
this model before validation (it is not a model a case names)."""


def _vehicle_tag(v: Any) -> str | None:
    model = v.get("model") if isinstance(v, dict) else getattr(v, "model", None)
    return model if isinstance(model, str) and (model in VEHICLE_MODELS or model == PLATOON) else None


if TYPE_CHECKING:  # the generated sections are values to mypy: the base class types their use
    OneVehicleSection = _VehicleSection
else:
    OneVehicleSection = Annotated[
        Annotated[Tatra815Section, Tag("tatra815")]
        | Annotated[QuarterCarSection, Tag("quarter_car")]
        | Annotated[MovingForceSection, Tag("moving_force")]
        | Annotated[MultibodySection, Tag("multibody")],
        Discriminator(_vehicle_tag),
    ]


class PlatoonSection(_VehicleSection):
    """``[[vehicles]]``: several vehicles one behind the other in one passage (they do not interact).
    Each table is a ``[vehicle]`` section (a preset, or a model and its keys) and, after the first,
    ``headway_m``: the clear distance [m] from the last axle of the vehicle ahead to its own first axle."""

    model: Literal["platoon"] = Field(description="several vehicles ([[vehicles]])")
    vehicles: Annotated[list[OneVehicleSection], Field(min_length=2, description="the vehicles, front first")]
    headways_m: list[Annotated[float, Field(ge=0.0, allow_inf_nan=False)]] = Field(
        description="clear distance [m] from the last axle of each vehicle to the first of the next"
    )

    def build(self) -> VehicleModel:
        return platoon([v.build() for v in self.vehicles], self.headways_m)

    @classmethod
    def dofs_of(cls, raw: Any) -> tuple[str, ...] | None:
        names: list[str] = []
        for n, entry in enumerate(raw.get("vehicles", []) if isinstance(raw, dict) else [], start=1):
            model = VEHICLE_MODELS.get(str(entry.get("model"))) if isinstance(entry, dict) else None
            dofs = model.dofs_of(entry) if model is not None else None
            if dofs is None:
                return None
            names += [f"v{n}_{d}" for d in dofs]
        return tuple(names)


if TYPE_CHECKING:
    VehicleSection = _VehicleSection
else:
    VehicleSection = Annotated[
        Annotated[Tatra815Section, Tag("tatra815")]
        | Annotated[QuarterCarSection, Tag("quarter_car")]
        | Annotated[MovingForceSection, Tag("moving_force")]
        | Annotated[MultibodySection, Tag("multibody")]
        | Annotated[PlatoonSection, Tag(PLATOON)],
        Discriminator(_vehicle_tag),
    ]


# ---------------------------------------------------------------------------------------------------
# [slab], [foundation]


SLAB_PARAMS = {
    "lx": Param(
        "slab length along the road lx",
        "m",
        gt=0.0,
        plausible=(1.0, 30.0, "slabs of jointed pavements are 3.5–6 m long (the paper: 6 m)"),
    ),
    "ly": Param(
        "slab width ly",
        "m",
        gt=0.0,
        plausible=(1.0, 20.0, "a slab is one or two lanes wide, 3–4.5 m each (the paper: 3.75 m)"),
    ),
    "h": Param(
        "slab thickness h",
        "m",
        gt=0.0,
        plausible=(0.05, 1.0, "concrete pavement slabs are 0.15–0.40 m thick (the paper: 0.24 m)"),
    ),
    "E": Param(
        "Young's modulus of the concrete E",
        "Pa",
        gt=0.0,
        plausible=(5e9, 1e11, "EN 1992-1-1, Table 3.1: Ecm = 27–44 GPa (the paper: 37.5 GPa)"),
    ),
    "nu": Param("Poisson's ratio ν", "-", gt=-1.0, lt=0.5, after=", −1 < ν < 0.5"),
    "rho": Param(
        "density of the concrete ρ",
        "kg/m³",
        gt=0.0,
        plausible=(
            1000.0,
            3500.0,
            "EN 1991-1-1, Table A.1: normal-weight concrete 2400 kg/m³ (the paper: 2500)",
        ),
    ),
    "omega_b": Param("circular frequency of damping ω_b", "rad/s", ge=0.0),
    "zeta": Param(
        "damping ratio ζ of every slab mode, each damped by 2·ω_b + 2·ζ·ω_k",
        "-",
        ge=0.0,
        lt=1.0,
        after=", 0 ≤ ζ < 1 (0: ω_b alone, the paper's)",
        plausible=(
            1e-3,
            0.2,
            "a concrete slab on soil is damped at a few per cent of critical",
        ),
    ),
}
"""The slab's physical parameters (those of :class:`pavedyn.slab.Plate`), declared once."""

SLAB_DEFAULTS = {"zeta": 0.0}
"""The slab's parameters that a case may leave out, with their values."""

FOUNDATION_PARAMS = {
    "K": Param(
        "Winkler modulus of the foundation K",
        "N/m³",
        gt=0.0,
        plausible=(
            5e6,
            1e9,
            "moduli of subgrade reaction are 13–400 MN/m³ (50–1500 pci; the paper: 171.8 MN/m³)",
        ),
    ),
    "Gp": Param(
        "shear modulus of a Pasternak layer Gp",
        "N/m",
        ge=0.0,
        after=": 0 (default) is the Winkler foundation",
        plausible=(
            1e4,
            2e8,
            "the shear layer's closed forms need Gp < 2·√(K·D), 1.7e8 N/m for the paper's slab; "
            "beyond, the layer carries more than the plate (docs/slab.md, Pasternak foundation)",
        ),
    ),
}
"""The foundation's parameters (those of :class:`pavedyn.slab.Foundation`), declared once."""


class _Declared(_Section):
    """A section generated from declarations (:func:`pydantic.create_model`)."""

    if TYPE_CHECKING:  # its keys exist only at run time, as the declarations make them

        def __getattr__(self, name: str) -> Any: ...


_SLAB_KEYS: dict[str, Any] = {
    **{name: _field(p) for name, p in SLAB_PARAMS.items()},
    "modes": Annotated[
        list[Annotated[int, Field(ge=1)]],
        Field(
            min_length=2,
            max_length=2,
            description="size of the modal basis [M, N]: M functions along x and N along y, each ≥ 1",
        ),
    ],
    "edges": (
        Literal["simply_supported", "free"],
        Field(
            default="simply_supported",
            description='"simply_supported": the paper\'s sine basis; "free": the isolated slab\'s free '
            "edges (Rayleigh–Ritz basis with its rigid heave, pitch and roll)",
        ),
    ),
    "contact": (
        Literal["point", "patch"],
        Field(
            default="point",
            description='how a wheel meets the slab: "point" (the paper\'s point contact) or "patch" (its '
            "load spread over the tyre contact rectangle, [output] contact_patch or the square of area "
            "G/tyre_pressure of the heaviest static wheel load G: the load rolls onto a free edge over "
            "the patch length instead of appearing at once)",
        ),
    ),
    "y_track": Annotated[
        float
        | Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=1, max_length=4)],
        Field(
            description="wheel path y_track [m], 0 < y_track < ly; or a list of paths [y1, y2] between "
            "which each axle's load is split equally (e.g. the wheel near the edge and the other)"
        ),
    ],
}

if TYPE_CHECKING:
    SlabSection = _Declared
    FoundationSection = _Declared
else:
    SlabSection = create_model(
        "SlabSection",
        __base__=_Declared,
        __module__=__name__,
        __doc__="""``[slab]``: Kirchhoff plate, simply supported sine basis of ``modes = [M, N]`` terms
    (docs/model.md#slab).""",
        **{k: (v, SLAB_DEFAULTS[k]) if k in SLAB_DEFAULTS else v for k, v in _SLAB_KEYS.items()},
    )
    FoundationSection = create_model(
        "FoundationSection",
        __base__=_Declared,
        __module__=__name__,
        __doc__="``[foundation]``: Winkler foundation, optionally with a Pasternak shear layer ``Gp``.",
        K=_field(FOUNDATION_PARAMS["K"]),
        Gp=(_field(FOUNDATION_PARAMS["Gp"]), 0.0),
    )


# ---------------------------------------------------------------------------------------------------
# [road]: a row of jointed slabs (docs/road.md); without it a case is one slab, as before


ROAD_PARAMS = {
    "gap_m": Param(
        "joint opening between neighbouring slabs (also the dowels' joint width z)",
        "m",
        ge=0.0,
        plausible=(1e-3, 0.05, "sawn contraction joints open 3–10 mm; expansion joints about 20 mm"),
    ),
    "approach_m": Param(
        "rigid ground before the first slab; the vehicle starts at x = −approach_m", "m", ge=0.0
    ),
    "exit_m": Param("rigid ground after the last slab", "m", ge=0.0),
    "enveloping_m": Param(
        "tyre enveloping: the wheel follows the moving average of the surface over this length (0: the "
        "point follower)",
        "m",
        ge=0.0,
        plausible=(0.0, 1.0, "tyre contact lengths are 0.1–0.35 m; ASTM E1926's IRI averages over 0.25 m"),
    ),
}
"""The road's own numeric keys, declared once."""

JOINT_PARAMS = {
    "k": Param(
        "aggregate interlock: a spring on the faces' relative deflection",
        "N/m per m",
        ge=0.0,
        plausible=(
            1e5,
            1e11,
            "k/(K·ℓ) of 0.01–100 spans LTE 1–98 % (Ioannides & Korovesis 1990); K·ℓ ≈ 1.2e8 N/m² for "
            "the paper's slab",
        ),
    ),
    "damping": Param("joint damping: a dashpot on the faces' relative velocity", "N·s/m per m", ge=0.0),
    "fault_m": Param(
        "faulting: the step of the surface from the approach face down to the leave face",
        "m",
        plausible=(1e-4, 0.1, "faults of jointed pavements are a few mm; 0.1 m is a kerb, not a fault"),
    ),
}
"""The keys of a joint, declared once."""

DOWEL_PARAMS = {
    "diameter_m": Param(
        "dowel diameter d",
        "m",
        gt=0.0,
        plausible=(
            0.01,
            0.06,
            "highway dowels are 25–38 mm, about h/8 (Snyder 2011, National Concrete Consortium)",
        ),
    ),
    "spacing_m": Param(
        "distance between neighbouring dowels",
        "m",
        gt=0.0,
        after=", at most the slab's width",
        plausible=(
            0.1,
            1.0,
            "dowels are placed at 300 mm (12 in; Snyder 2011, National Concrete Consortium)",
        ),
    ),
    "E": Param(
        "Young's modulus of the dowel", "Pa", gt=0.0, plausible=(1e10, 3e11, "steel 200 GPa; GFRP 40–60 GPa")
    ),
    "support_modulus": Param(
        "modulus of dowel support K_d, the concrete bearing on the bar",
        "N/m³",
        gt=0.0,
        plausible=(5e10, 1e12, "0.3–1.5e6 pci = 81–407 GN/m³ (Huang 2004, §4.3)"),
    ),
    "nu": Param("Poisson's ratio of the dowel", "-", gt=-1.0, lt=0.5),
    "edge_distance_m": Param("least distance of a dowel from either side of the slab", "m", ge=0.0),
}
"""The keys of ``dowels = {…}``, declared once."""

ROAD_SLAB_KEYS = ("lx", "ly", "h", "E", "nu", "rho", "omega_b", "zeta", "modes", "K", "Gp")
"""The keys a ``[[road.slabs]]`` table may override: [slab]'s physics and size, and the foundation
under it (ly, omega_b and zeta only to the values of [slab]: docs/road.md)."""

_SLAB_DOCS = {k: p.description for k, p in SLAB_PARAMS.items()} | {
    "modes": "size of the slab's basis [M, N], each ≥ 1"
}


def _override(kind: Any, description: str | None) -> Any:
    """An optional key of [[road.slabs]]: the [slab] key's type, None (default) for [slab]'s value."""
    return (Annotated[kind | None, Field(description=description)], None)


if TYPE_CHECKING:
    DowelSection = _Declared
    JointSection = _Declared
    RoadSlabSection = _Declared
else:
    DowelSection = create_model(
        "DowelSection",
        __base__=_Declared,
        __module__=__name__,
        __doc__="``dowels = {…}``: a row of dowel bars across the joint (Friberg's stiffness, docs/road.md).",
        diameter_m=_field(DOWEL_PARAMS["diameter_m"]),
        spacing_m=_field(DOWEL_PARAMS["spacing_m"]),
        E=(_field(DOWEL_PARAMS["E"]), 200e9),
        support_modulus=(_field(DOWEL_PARAMS["support_modulus"]), 4.07e11),
        nu=(_field(DOWEL_PARAMS["nu"]), 0.3),
        edge_distance_m=(_field(DOWEL_PARAMS["edge_distance_m"]) | None, None),
    )
    JointSection = create_model(
        "JointSection",
        __base__=_Declared,
        __module__=__name__,
        __doc__="``[road.joints]`` (every joint) or one entry of ``[[road.joints]]`` (joint i, from 1).",
        k=(_field(JOINT_PARAMS["k"]), 0.0),
        damping=(_field(JOINT_PARAMS["damping"]), 0.0),
        fault_m=(_field(JOINT_PARAMS["fault_m"]), 0.0),
        dowels=(
            Annotated[DowelSection | None, Field(description="dowel bars; omitted: none")],
            None,
        ),
    )
    RoadSlabSection = create_model(
        "RoadSlabSection",
        __base__=_Declared,
        __module__=__name__,
        __doc__="``[[road.slabs]]``: one slab, overriding any key of [slab] (and K, Gp of [foundation]).",
        **{k: _override(v, _SLAB_DOCS.get(k)) for k, v in _SLAB_KEYS.items() if k in ROAD_SLAB_KEYS},
        K=_override(_field(FOUNDATION_PARAMS["K"]), FOUNDATION_PARAMS["K"].description),
        Gp=_override(_field(FOUNDATION_PARAMS["Gp"]), FOUNDATION_PARAMS["Gp"].description),
    )


def _count_or_list(v: Any) -> str | None:
    if isinstance(v, list | tuple):
        return "list"
    if isinstance(v, int) and not isinstance(v, bool):
        return "count"
    return None


def _table_or_list(v: Any) -> str | None:
    if isinstance(v, list | tuple):
        return "list"
    if isinstance(v, dict) or isinstance(v, _Section):
        return "table"
    return None


class _Road(_Declared):
    """``[road]``: a row of jointed free-edge slabs along x (docs/road.md), and the surface on it:
    ``profile`` (docs/profiles.md), ``enveloping_m``."""

    profile: Annotated[
        str | dict[str, Any] | None,
        Field(
            description='the road profile: a CSV or ERD file (relative to the case file), or {iso8608 = "C", '
            "seed = 1} (docs/profiles.md); none: the flat road"
        ),
    ] = None

    slabs: Annotated[
        Annotated[Annotated[int, Field(ge=1, le=200)], Tag("count")]
        | Annotated[list[RoadSlabSection], Field(min_length=1, max_length=200), Tag("list")],
        Discriminator(
            _count_or_list,
            custom_error_type="slabs_type",
            custom_error_message="must be a number of slabs N (copies of [slab]) or [[road.slabs]] tables",
        ),
        Field(description="N (N copies of [slab]) or [[road.slabs]] tables, each overriding any [slab] key"),
    ]
    joints: Annotated[
        Annotated[JointSection, Tag("table")] | Annotated[list[JointSection], Tag("list")],
        Discriminator(
            _table_or_list,
            custom_error_type="joints_type",
            custom_error_message="must be a table [road.joints] (every joint) or [[road.joints]] (one each)",
        ),
        Field(
            description="[road.joints]: every joint alike; or [[road.joints]], one table per joint in order"
        ),
    ] = JointSection()
    window: Annotated[
        int | None,
        Field(
            ge=1,
            le=200,
            description="integrate each passage in an active window of slabs: this many slabs on either side "
            'of those under the wheels, in the window\'s own modes (docs/road.md, "Active window"; an '
            "approximation: off by default); none: the whole road's modes",
        ),
    ] = None


if TYPE_CHECKING:
    RoadSection = _Road
else:
    RoadSection = create_model(
        "RoadSection",
        __base__=_Road,
        __module__=__name__,
        __doc__=_Road.__doc__,
        gap_m=(_field(ROAD_PARAMS["gap_m"]), 0.01),
        approach_m=(_field(ROAD_PARAMS["approach_m"]), 0.0),
        exit_m=(_field(ROAD_PARAMS["exit_m"]), 0.0),
        enveloping_m=(_field(ROAD_PARAMS["enveloping_m"]), DEFAULT_ENVELOPING_M),
    )


# ---------------------------------------------------------------------------------------------------
# [study]


_SPEED = (1.0, 250.0, "road vehicles: the paper's study is 5–130 km/h")
SPEED_RANGE_PARAMS = {
    "start": Param("first speed", "km/h", gt=0.0, plausible=_SPEED),
    "stop": Param("last speed", "km/h", gt=0.0, after=", ≥ start", plausible=_SPEED),
    "step": Param("speed step", "km/h", gt=0.0),
}
"""The keys of ``speeds_kmh = {start, stop, step}``, declared once."""
STUDY_PARAMS = {
    "dt": Param("time step", "s", gt=0.0, after=": the RK4 step, or the observation grid of scipy"),
    "output_dt": Param("interval of the stored time histories", "s", gt=0.0),
}
"""The numeric keys of ``[study]``, declared once."""

if TYPE_CHECKING:
    SpeedRange = _Declared
else:
    SpeedRange = create_model(
        "SpeedRange",
        __base__=_Declared,
        __module__=__name__,
        __doc__="``speeds_kmh = {start, stop, step}``: from start to stop inclusive [km/h].",
        **{name: _field(p) for name, p in SPEED_RANGE_PARAMS.items()},
    )


def _speeds_tag(v: Any) -> str | None:
    if isinstance(v, list | tuple):
        return "list"
    if isinstance(v, dict | SpeedRange):
        return "range"
    return None


SpeedsKmh = Annotated[
    Annotated[
        list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]],
        Field(min_length=1),
        Tag("list"),
    ]
    | Annotated[SpeedRange, Tag("range")],
    Discriminator(
        _speeds_tag,
        custom_error_type="speeds_type",
        custom_error_message="must be a list of speeds or a table {start, stop, step} [km/h]",
    ),
]


class VariantSection(_Section):
    """``[[study.variants]]``: an initial state of the vehicle, velocities zero."""

    name: Annotated[str, Field(min_length=1, description="label of the variant in tables and files")]
    r0: Annotated[
        list[Annotated[float, Field(allow_inf_nan=False)]] | None,
        Field(description="initial coordinates, one per vehicle dof [m or rad]; omitted: at rest"),
    ] = None


def _distinct(seeds: list[int]) -> list[int]:
    repeated = sorted({x for x in seeds if seeds.count(x) > 1})
    if repeated:
        from pydantic_core import PydanticCustomError

        raise PydanticCustomError(
            "seeds_repeated", "each seed once: {repeated} repeated", {"repeated": repeated}
        )
    return seeds


class _Study(_Declared):
    def speeds(self) -> tuple[float, ...]:
        """The study's speeds [km/h], a range expanded (:func:`pavedyn.study.speeds_range`)."""
        s = self.speeds_kmh
        if isinstance(s, SpeedRange):
            return speeds_range(s.start, s.stop, s.step)
        return tuple(float(v) for v in s)


_STUDY_KEYS: dict[str, Any] = {
    "speeds_kmh": Annotated[
        SpeedsKmh,
        Field(description="speeds [km/h]: a list or {start, stop, step}"),
        SPEED_RANGE_PARAMS["start"].plausible_range,
    ],
    "dt": _field(STUDY_PARAMS["dt"]),
    "integrator": (
        Literal["rk4", "scipy", "modal"],
        Field(
            default="rk4",
            description='"rk4" (fixed step, the paper\'s), "scipy" (adaptive solve_ivp) or "modal" '
            "(exact modal propagation: a step not limited by the highest slab mode, for many modes)",
        ),
    ),
    "output_dt": (_field(STUDY_PARAMS["output_dt"]), 1e-3),
    "variants": (
        Annotated[
            list[VariantSection] | None,
            Field(description="initial states of the vehicle; omitted: one variant 'rest'"),
        ],
        None,
    ),
    "seeds": (
        Annotated[
            list[Annotated[int, Strict(), Field(ge=0)]] | None,
            Field(
                min_length=1,
                description="seeds of the random road profile ([road] profile = {iso8608 = …}): every "
                "passage is repeated on each seed's realisation (docs/profiles.md); omitted: the "
                "profile's own",
            ),
            AfterValidator(lambda v: v if v is None else _distinct(v)),
        ],
        None,
    ),
}

if TYPE_CHECKING:
    StudySection = _Study
else:
    StudySection = create_model(
        "StudySection",
        __base__=_Study,
        __module__=__name__,
        __doc__="``[study]``: what to run.",
        **_STUDY_KEYS,
    )


# ---------------------------------------------------------------------------------------------------
# [output]: which files a run writes (no physics, so every key has a default)


class OutputSection(_Section):
    """``[output]``: what a run writes besides summary.csv, case.resolved.toml and run.json."""

    histories: bool = Field(default=True, description="write histories.nc (time histories, NetCDF)")
    figures: bool = Field(default=True, description="write figures/ (PNG and SVG)")
    report: bool = Field(default=True, description="write report.html (needs figures for its plots)")
    stresses: bool = Field(
        default=False,
        description="add the largest bottom-fibre principal stress over the slab and the passage, "
        "sigma_max_MPa (and where it is, x_sigma_max_m, y_sigma_max_m), and sigma_max_MPa_p<i> at the probes",
    )
    probes: Annotated[
        list[
            Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=2, max_length=2)]
        ],
        Field(
            description="points [[x, y], ...] [m] on the slab: adds w_max_mm_p<i> (largest deflection "
            "there, at every step), i from 1, and with stresses sigma_max_MPa_p<i> (largest bottom-fibre "
            "principal stress there)"
        ),
    ] = []
    tyre_pressure: Annotated[
        float,
        Field(
            gt=0.0,
            allow_inf_nan=False,
            description='tyre contact pressure [Pa] for the stresses (and [slab] contact = "patch"): '
            "each wheel's load acts on a square patch of area G/tyre_pressure, G its static load",
        ),
        Plausible(1e5, 2e6, "Pa", SOURCE_TYRES),
    ] = 0.8e6
    contact_patch: Annotated[
        list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]] | None,
        Field(
            min_length=2,
            max_length=2,
            description="sides [a, b] [m] of the tyre contact rectangle (a along x) for the stresses "
            '(and [slab] contact = "patch"), instead of the square of area G/tyre_pressure',
        ),
        Plausible(0.05, 1.0, "m", "a lorry tyre's contact patch is 0.15–0.35 m a side (Cebon 1999)"),
    ] = None
    static_functions: Annotated[
        list[Annotated[int, Field(ge=1)]] | None,
        Field(
            min_length=2,
            max_length=2,
            description="size [M, N] of the static reference model of the stresses (functions along x "
            "and y, used for static solves only; at most 20000 in all with free edges); omitted: 4 per "
            "side of the smallest tyre patch",
        ),
    ] = None
    modal_states: bool = Field(
        default=False,
        description="also write the slab's modal coordinates q (time × mode, [m]) into histories.nc and "
        "keep them for StudyResult.field; off by default for size (n_time × n_modes per passage)",
    )
    quasi_static: bool = Field(
        default=False,
        description="also run every passage quasi-statically (inertia ignored) and add the columns "
        "w_qs_max_mm and daf_w = w_max / w_qs_max (dynamic amplification of the deflection)",
    )
    passage_speeds_kmh: Annotated[
        list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]] | None,
        Field(
            description="speeds of the time-course figures (nearest computed); omitted: the one nearest 60"
        ),
    ] = None


class CaseModel(_Section):
    name: Annotated[
        str | None,
        Field(
            min_length=1,
            description="name of the case: the default output directory runs/<name>, the report's title; "
            "omitted: the file's name without .toml",
        ),
    ] = None
    vehicle: VehicleSection
    slab: SlabSection
    foundation: FoundationSection
    road: RoadSection | None = None
    study: StudySection
    output: OutputSection = OutputSection()


def plausible_range(cls: type[_Section], key: str) -> Plausible | None:
    """The plausible range declared with a key (None for a key without one)."""
    return next((m for m in cls.model_fields[key].metadata if isinstance(m, Plausible)), None)


def plausible_ranges() -> dict[str, Plausible]:
    """Every declared plausible range, by key path (``vehicle.m1``, ``study.speeds_kmh.start``,
    ``vehicle.bodies[].mass`` for a key of every entry of a multibody vehicle's list)."""
    classes: list[tuple[str, type[_Section]]] = [("vehicle", c) for c in VEHICLE_MODELS.values()]
    classes += [
        ("slab", SlabSection),
        ("foundation", FoundationSection),
        ("road", RoadSection),
        ("road.joints", JointSection),
        ("road.joints.dowels", DowelSection),
        ("road.slabs", RoadSlabSection),
        ("study", StudySection),
        ("study.speeds_kmh", SpeedRange),
        ("output", OutputSection),
    ]
    out: dict[str, Plausible] = {}
    for prefix, cls in classes:
        for key in cls.model_fields:
            p = plausible_range(cls, key)
            if p is not None:
                out[f"{prefix}.{key}"] = p
    for table, cls in VEHICLE_TABLES.items():  # each entry of the list: vehicle.bodies[].mass
        for key in cls.model_fields:
            p = plausible_range(cls, key)
            if p is not None:
                out[f"vehicle.{table}[].{key}"] = p
    return out


def _section_class(section: str, data: Any) -> type[_Section] | None:
    if section == "vehicle":
        model = str(data.get("model")) if isinstance(data, dict) else ""
        return PlatoonSection if model == PLATOON else VEHICLE_MODELS.get(model)
    others: dict[str, type[_Section]] = {
        "slab": SlabSection,
        "foundation": FoundationSection,
        "road": RoadSection,
        "study": StudySection,
        "output": OutputSection,
    }
    return others.get(section)


def section_keys(section: str, resolved: dict[str, Any]) -> tuple[str, ...] | None:
    """The keys that ``[section]`` of a resolved case accepts (for the vehicle, those of its model);
    None for a section the schema does not know."""
    cls = _section_class(section, resolved.get(section))
    return None if cls is None else tuple(cls.model_fields)


def _container_class(loc: list[str], data: dict[str, Any]) -> type[_Section] | None:
    """The section class that holds the last key of ``loc`` (for 'did you mean')."""
    if len(loc) < 2:
        return None
    section = _section_class(loc[0], data.get(loc[0]))
    if loc[:2] == ["vehicle", "vehicles"] and len(loc) == 4 and loc[2].isdigit():  # a table of [[vehicles]]
        entries = data["vehicle"].get("vehicles", [])
        entry = entries[int(loc[2])] if int(loc[2]) < len(entries) else None
        return _section_class("vehicle", entry)
    if loc[0] == "study" and len(loc) >= 3:
        if loc[1] == "speeds_kmh":
            return SpeedRange
        if loc[1] == "variants":
            return VariantSection
    if loc[0] == "road" and len(loc) >= 3:
        inner = [p for p in loc[1:-1] if not p.isdigit()]
        return {
            ("slabs",): RoadSlabSection,
            ("joints",): JointSection,
            ("joints", "dowels"): DowelSection,
        }.get(tuple(inner))
    return section if len(loc) == 2 else None


_VEHICLE_PARAMS: dict[str, type] = {"tatra815": Tatra815Params, "quarter_car": QuarterCarParams}


def declarations(section: str, values: dict[str, Any]) -> dict[str, Param]:
    """The declared parameters of ``[section]`` (for ``[vehicle]``, those of ``values["model"]``):
    what ``pavedyn presets --values`` shows each value's unit and meaning from."""
    if section == "vehicle":
        params = _VEHICLE_PARAMS.get(str(values.get("model")))
        return declared(params) if params is not None else {}
    tables = {"slab": SLAB_PARAMS, "foundation": FOUNDATION_PARAMS, "study": STUDY_PARAMS}
    return tables.get(section, {})
