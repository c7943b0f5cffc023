"""Options of the transient EHL contact law (:class:`vtmodel.laws.ehl.EhlContact`), validated once.

``simulate(..., contact="ehl", contact_options={...})`` passes its keys as keywords; each has a default, a unit and an
allowed range, and a value outside it is a :class:`~contact.errors.ParameterError` naming the option.  The defaults
and what they were measured against: the docstring below and docs/decisions.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from contact import validation as check
from contact.errors import ParameterError

__all__ = ["DEFAULT_EHL_STEP_ANGLE", "DEFAULT_FIELD_REVERSAL_WINDOW", "DEFAULT_GRID_MARGIN", "DEFAULT_GRID_SLACK",
           "DEFAULT_NODES", "DEFAULT_REVERSAL_STEP_WINDOW", "DEFAULT_STEP_GROWTH", "MIN_NODES", "EhlOptions"]

#: nodes of every EHL grid (below contact.reynolds.TWO_GRID_MIN_NODES: at this size the LU-preconditioned
#: Newton solves are about 30 % cheaper per step than the two-grid ones at 384)
DEFAULT_NODES = 320
#: fewest nodes of an EHL grid accepted (3 per Hertz semi-width at the nose; flank grids that need more for the
#: contact solvers' resolution floor get them, counted in describe()["grid_refinements"])
MIN_NODES = 64
DEFAULT_EHL_STEP_ANGLE = math.radians(0.2)
DEFAULT_STEP_GROWTH = 2.5
DEFAULT_REVERSAL_STEP_WINDOW = math.radians(6.0)
DEFAULT_FIELD_REVERSAL_WINDOW = math.radians(4.0)
#: a new EHL grid spans DEFAULT_GRID_MARGIN x the flooded lengths; the grid changes when a side falls short of
#: them or exceeds DEFAULT_GRID_SLACK x them
DEFAULT_GRID_MARGIN = 1.2
DEFAULT_GRID_SLACK = 1.6


@dataclass(frozen=True)
class EhlOptions:
    """The validated options of the EHL law (frozen; :meth:`from_keywords` names unknown keys).

    Parameters
    ----------
    nodes : int, optional
        Nodes of every EHL grid (default ``DEFAULT_NODES`` = 320, at least ``MIN_NODES``; a long flank grid
        gets more where the solvers' resolution floor needs them).  Default engine, 1400 / 3000 / 3600 rpm: 25 /
        18 / 16 nodes per Hertz semi-width at the nose.  At 3000 rpm the minimum, nose and +-50 deg films and the
        friction energy are within 0.6 % of 640 nodes, 0.8 % of doubled domain lengths and 1.9 % of a halved EHL
        step (``benchmarks/coupled_cycle.py``).
    ehl_step_angle : float
        Cam angle between EHL solves within ``reversal_step_window`` of an entrainment
        reversal [rad] (default 0.2 deg).
    step_growth : float
        Away from the reversals the EHL step is ``step_growth`` x ``ehl_step_angle`` [-]
        (default 2.5; 1 for a uniform step).  The squeeze film through the reversals is
        the fast transient (the minimum films sit 2 deg past them); on the flanks and at
        the nose the film follows the slowly changing kinematics.
    reversal_step_window : float
        Half-width of the cam-angle windows around the reversals with the fine EHL step [rad]
        (default 6 deg).
    field_every : int
        Store p(x), h(x), tau(x) every ``field_every`` EHL steps (0: never), at every EHL step
        within ``field_reversal_window`` of an entrainment reversal and within one EHL step of the nose
        (so the nose's stress map is taken within half an EHL step of it).
    field_reversal_window : float
        Half-width of the cam-angle windows around the reversals with every field stored [rad].
    window_load_fraction : float
        The EHL window is where the quasi-static load estimate exceeds this
        fraction of its maximum [-].
    domain_factor : float
        Half-length of the storage grid of the stored fields (and of the planned stress map) in Hertz
        semi-widths of the largest estimated load over the window [-] (default 3).  The EHL solves on its own
        flooded grids (``length_factor``).
    length_factor : float
        Multiplies the flooded inlet and outlet lengths of :func:`vtmodel.laws.ehl_grid.flooded_lengths` [-]
        (default 1: inlet max(4.5 b, 10 sqrt(2 R h_c)), outlet max(1.5 b, 3 sqrt(2 R h_c))).
    grid_margin : float
        A new grid spans this multiple of the flooded lengths on each side [-] (default 1.2).
    grid_slack : float
        The grid changes when a side exceeds this multiple of its flooded length (or falls short of it) [-]
        (default 1.6, > ``grid_margin``).
    separation_gap : float
        Film value reported while cam and tappet are apart [m] (default 5 um).
    separation_load_fraction : float
        Below this fraction of the estimated peak load the contact counts as separated (film
        dropped, ``separation_gap`` reported, restarted from the steady film on contact) [-]
        (default 0.01; docs/decisions.md).
    newton_tolerance : float
        Newton tolerance of the transient EHL solves [-] (default 1e-4; against 1e-6 the minimum,
        nose and reversal films change by < 0.05 % at 40 % fewer iterations).
    stress_workers : int, optional
        Subsurface stress maps of the stored steps.  None (default): computed by the run's stress
        observer (:class:`vtmodel.laws.stress_stream.StressObserver`) in a process or thread of their
        own while the run goes on, in blocks of ``STRESS_BLOCK`` stored steps, when the process may
        use two or more CPUs.  1: after the run, in the calling thread (sweeps running one process
        per core pass 1).  The results are the same either way.  Other values set the threads of the
        refitted maps (see :meth:`stored_fields`).
    scheme : str
        Time discretisation of the EHL: ``"bdf2"`` (default) or ``"euler"``.
    max_force_change : float
        Relative change of the contact force that triggers an early EHL solve [-].
    thermal : bool
        Flash temperatures and the friction at temperature per EHL step (:mod:`vtmodel.thermal_channels`).
    thermal_film_correction : bool
        With ``thermal``: the inlet shear-heating reduction of the film channels (:mod:`vtmodel.thermal_channels`).
    separated_film : bool
        The open cam-tappet gap keeps its oil (default True: squeeze and rolling film of the normal-force law,
        :class:`~vtmodel.laws.hertz.HertzContact`, docs/separations.md); False: the dry law alone.
    """

    nodes: int | None = None
    ehl_step_angle: float = DEFAULT_EHL_STEP_ANGLE
    step_growth: float = DEFAULT_STEP_GROWTH
    reversal_step_window: float = DEFAULT_REVERSAL_STEP_WINDOW
    field_every: int = 5
    window_load_fraction: float = 0.05
    domain_factor: float = 3.0
    separation_gap: float = 5e-6
    separation_load_fraction: float = 0.01
    newton_tolerance: float = 1e-4
    stress_workers: int | None = None
    scheme: str = "bdf2"
    max_force_change: float = 0.2
    field_reversal_window: float = DEFAULT_FIELD_REVERSAL_WINDOW
    length_factor: float = 1.0
    grid_margin: float = DEFAULT_GRID_MARGIN
    grid_slack: float = DEFAULT_GRID_SLACK
    thermal: bool = False
    separated_film: bool = True
    thermal_film_correction: bool = False

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)

        nodes = DEFAULT_NODES if self.nodes is None else check.integer("nodes", self.nodes, "-", 1, 8192)
        if nodes < MIN_NODES:
            raise ParameterError("nodes", nodes, "-", f">= {MIN_NODES} (and <= 8192)",
                                 "fewer nodes leave under 3 per Hertz semi-width at the nose of the EHL grid, "
                                 "the contact solvers' resolution floor")
        put("nodes", nodes)
        put("ehl_step_angle", check.in_range("ehl_step_angle", self.ehl_step_angle, "rad", 1e-6, math.radians(2.0)))
        put("step_growth", check.in_range("step_growth", self.step_growth, "-", 1.0, 10.0))
        put("reversal_step_window", check.in_range("reversal_step_window", self.reversal_step_window, "rad", 0.0,
                                                   math.pi))
        put("field_every", int(check.in_range("field_every", self.field_every, "-", 0, 10**6)))
        put("window_load_fraction", check.in_range("window_load_fraction", self.window_load_fraction, "-", 1e-4,
                                                   0.5))
        put("domain_factor", check.in_range("domain_factor", self.domain_factor, "-", 2.0, 50.0))
        put("separation_gap", check.positive("separation_gap", self.separation_gap, "m"))
        put("separation_load_fraction", check.in_range("separation_load_fraction", self.separation_load_fraction,
                                                       "-", 1e-5, 0.2))
        put("newton_tolerance", check.in_range("newton_tolerance", self.newton_tolerance, "-", 1e-10, 1e-2))
        if self.stress_workers is not None:
            put("stress_workers", check.integer("stress_workers", self.stress_workers, "-", 1, 1024))
        put("scheme", check.choice("scheme", self.scheme, ("euler", "bdf2")))
        put("max_force_change", check.in_range("max_force_change", self.max_force_change, "-", 1e-3, 10.0))
        put("field_reversal_window", check.in_range("field_reversal_window", self.field_reversal_window, "rad", 0.0,
                                                    math.pi))
        put("length_factor", check.in_range("length_factor", self.length_factor, "-", 0.25, 20.0))
        put("grid_margin", check.in_range("grid_margin", self.grid_margin, "-", 1.0, 4.0))
        put("grid_slack", check.in_range("grid_slack", self.grid_slack, "-", 1.0, 10.0))
        if self.grid_slack <= self.grid_margin:
            raise ParameterError("grid_slack", self.grid_slack, "-", f"> grid_margin = {self.grid_margin}")
        for name in ("thermal", "separated_film", "thermal_film_correction"):
            value = getattr(self, name)
            if not isinstance(value, bool):
                raise ParameterError(name, value, "", "True or False")
        if self.thermal_film_correction and not self.thermal:
            raise ParameterError("thermal_film_correction", True, "", "False unless thermal=True")

    @classmethod
    def names(cls) -> tuple:
        """The option names, in declaration order."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_keywords(cls, field: str = "EHL law option", **keywords) -> EhlOptions:
        """Options from keywords; an unknown name is a ParameterError naming ``field`` and the closest names."""
        check.known_names(field, keywords, cls.names())
        return cls(**keywords)
