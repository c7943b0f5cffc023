"""Thermal channels of the coupled EHL contact: flash temperatures and the friction at temperature per EHL step.

With ``simulate(..., contact="ehl", contact_options={"thermal": True})`` every committed EHL solve is followed by
:func:`contact.thermal_contact.thermal_contact_state`: the frictional heat divided between cam and tappet (Blok's
postulate, each body a half-space moving at its own surface speed, u_c = u + u_s/2 and u_t = u - u_s/2 along the
entrainment direction of the EHL grid), the film's viscosity and limiting shear at the film temperature, and the
viscous friction evaluated again at that temperature. The friction channels of the step (``friction_force``,
``viscous_friction``, ``friction_coefficient``, ``friction_power``) and the coefficient of friction fed back to the
chain then hold the thermal values; the film and the pressure stay those of the isothermal EHL solve (the inlet
shear heating, which would thin the film by a few per cent at these speeds, is not modelled). The stored fields
(p, h, tau) are the isothermal ones.

Channels (temperatures absolute, [K]; the bulk of both bodies at the oil's inlet temperature T0):
``flash_temperature`` the larger surface temperature rise of the two bodies above T0 [K];
``cam_surface_temperature`` and ``tappet_surface_temperature`` T0 + their maximum rise; ``film_temperature``
T0 + the maximum mean-film temperature rise (surface + the film's own shear heating). Outside the EHL window (no
friction) the rises are 0.

Heating time of a slow surface. The tappet's surface speed passes through zero on the flanks; a body slower than
the crossover speed of its heating time is taken as the stationary source heated for that time
(:mod:`contact.heat_partition`). The heating time is the dwell of the contact within one Hertz semi-width b on the
slow surface: the shorter of its transit time 2 b / |u| and, as u passes through zero, 2 sqrt(2 b / |du/dt|) (du/dt
from the change of that surface speed between EHL steps); never below the other surface's transit time and at most
``MAX_HEATING_TIME``. Below the crossover speed of that time a surface is close to the stationary limit anyway
(Peclet number below about 1).
"""

from __future__ import annotations

import math

import numpy as np

from contact.flow_factors import lubricant_film
from contact.heat_partition import STEEL, ThermalBody
from contact.thermal_contact import inlet_thermal_film_factor, thermal_contact_state

__all__ = ["MAX_HEATING_TIME", "THERMAL_CHANNELS", "ThermalChannels"]

#: Longest heating time of a slow surface [s] (about a cam event at 3000 rpm).
MAX_HEATING_TIME = 0.01

#: Convergence of the surface temperature rise per step [K] (:func:`contact.thermal_contact.thermal_contact_state`).
TOLERANCE = 0.1

THERMAL_CHANNELS = {
    "flash_temperature": "K",
    "cam_surface_temperature": "K",
    "tappet_surface_temperature": "K",
    "film_temperature": "K",
}

#: Channels added by the inlet thermal correction of the film (``thermal_film_correction=True``).
FILM_CORRECTION_CHANNELS = {
    "thermal_film_factor": "-",
    "thermal_film_extrapolated": "-",
}


class ThermalChannels:
    """Thermal post-processing of the committed EHL steps of one run (state: the last surface temperature).

    Parameters
    ----------
    lubricant : Lubricant
        The oil (inlet temperature, viscosity-temperature law, conductivity).
    surfaces : Surfaces
        Roughness and boundary friction.
    width : float
        Contact length B [m] (the friction channels are per contact).
    cam, tappet : ThermalBody
        Thermal properties (default steel, :data:`contact.heat_partition.STEEL`).
    film_correction : bool
        Apply the inlet shear-heating reduction of the film (:func:`contact.thermal_contact.inlet_thermal_film_factor`,
        Wilson & Sheu 1983) to the film channels of each EHL step: ``film_thickness_min``,
        ``film_thickness_central``, ``separation_min``, ``separation_central`` and ``lambda_min`` are the EHL
        solve's positive separations times the factor C (a negative separation of the average flow model is left
        as solved, so the correction never thickens the film; the film channels are the lubricant film of the
        corrected separation, :func:`contact.flow_factors.lubricant_film`; ``lubrication_regime`` and
        ``flow_factor_extrapolated`` follow the corrected ``lambda_min``), reported as
        ``thermal_film_factor`` (1 outside the EHL window); ``thermal_film_extrapolated`` is 1 where the
        slide-roll ratio lay beyond the correlation's range (Z > 1, evaluated at Z = 1). A multiplier on the
        computed film only: the pressure, the friction at temperature and the stored fields keep the isothermal
        film of the solve.
    """

    def __init__(self, lubricant, surfaces, width: float, cam: ThermalBody = STEEL, tappet: ThermalBody = STEEL, *,
                 film_correction: bool = False):
        self.film_correction = bool(film_correction)
        self.lubricant = lubricant
        self.surfaces = surfaces
        self.width = float(width)
        self.cam = cam
        self.tappet = tappet
        self.reset()

    @classmethod
    def for_contact(cls, params, thermal, film_correction=False):
        """The channels of the EHL law's ``contact_options`` ``thermal`` and ``thermal_film_correction`` (both
        True or False; the correction only with ``thermal``) for the engine ``params``, or None without heat."""
        from contact.errors import ParameterError

        for name, value in (("thermal", thermal), ("thermal_film_correction", film_correction)):
            if not isinstance(value, bool):
                raise ParameterError(name, value, "", "True or False")
        if film_correction and not thermal:
            raise ParameterError("thermal_film_correction", True, "", "False unless thermal=True")
        if not thermal:
            return None
        return cls(params.lubricant, params.surfaces, params.cam.width, film_correction=film_correction)

    def reset(self):
        """Forget the previous steps (a new run)."""
        self._previous = None  # (time, cam speed, tappet speed, surface temperature, grid start, grid spacing)
        self._older = None  # the step before that

    def channels(self) -> dict:
        return {**THERMAL_CHANNELS, **(FILM_CORRECTION_CHANNELS if self.film_correction else {})}

    def quiet(self) -> dict:
        """Channel values without friction heat (outside the EHL window or separated)."""
        self._previous = self._older = None
        t0 = self.lubricant.inlet_temperature
        quiet = {"flash_temperature": 0.0, "cam_surface_temperature": t0, "tappet_surface_temperature": t0,
                 "film_temperature": t0}
        if self.film_correction:
            quiet.update(thermal_film_factor=1.0, thermal_film_extrapolated=0.0)
        return quiet

    def _heating_time(self, time, uc, ut, half_width):
        speeds = (abs(uc), abs(ut))
        slow = 0 if speeds[0] < speeds[1] else 1
        least = 2.0 * half_width / max(speeds[1 - slow], 1e-9)
        transit = 2.0 * half_width / max(speeds[slow], 1e-12)
        dwell = math.inf
        if self._previous is not None and time > self._previous[0]:
            rate = abs((uc, ut)[slow] - self._previous[1 + slow]) / (time - self._previous[0])
            if rate > 0.0:
                dwell = 2.0 * math.sqrt(2.0 * half_width / rate)
        return min(max(least, min(transit, dwell)), MAX_HEATING_TIME)

    def _predicted_temperature(self, time, grid):
        """Start of the surface-temperature iteration: the last step's, extrapolated linearly in time from the two
        last steps when both lie on this grid (at most one step ahead), else the last step's as it is."""
        last, older = self._previous, self._older
        if last is None:
            return None
        if older is None or last[4:] != grid or older[4:] != grid or not time > last[0] > older[0]:
            return last[3]
        ratio = min((time - last[0]) / (last[0] - older[0]), 1.0)
        return np.maximum(last[3] + ratio * (last[3] - older[3]), 0.0)

    def update(self, solution, time: float, sliding_speed: float) -> dict:
        """Channel values of a committed EHL step, and the friction channels at temperature (per contact)."""
        u = float(solution.entrainment_speed)
        uc = u + 0.5 * sliding_speed
        ut = u - 0.5 * sliding_speed
        dx = float(solution.x[1] - solution.x[0])
        half_width = max(solution.nodes_per_half_width * dx, dx) if math.isfinite(solution.nodes_per_half_width) \
            else dx
        heating_time = self._heating_time(time, uc, ut, half_width)
        grid = (float(solution.x[0]), dx)
        initial = self._predicted_temperature(time, grid)
        state = thermal_contact_state(solution, self.lubricant, self.surfaces, uc, ut, self.cam, self.tappet,
                                      heating_time=heating_time, tolerance=TOLERANCE, initial_temperature=initial,
                                      first_relaxation=0.5 if initial is None else 1.0)
        self._older = self._previous
        self._previous = (time, uc, ut, state.partition.temperature) + grid
        t0 = self.lubricant.inlet_temperature
        friction = state.friction_force * self.width
        load = solution.load_per_length
        film = {}
        if self.film_correction:
            factor, _, within = inlet_thermal_film_factor(self.lubricant, u, sliding_speed)
            # C thins a positive separation; a negative one (mean planes overlapping under asperity contact,
            # average flow model) is left as solved, so the correction never makes the lubricant film thicker
            h_min, h_central = (h * factor if h > 0.0 else h for h in (solution.h_min, solution.h_central))
            film = {"film_thickness_min": float(lubricant_film(h_min, self.surfaces)),
                    "film_thickness_central": float(lubricant_film(h_central, self.surfaces)),
                    "separation_min": h_min, "separation_central": h_central,
                    "lambda_min": h_min / self.surfaces.roughness,
                    "thermal_film_factor": factor, "thermal_film_extrapolated": 0.0 if within else 1.0}
        return {
            **film,
            "flash_temperature": state.flash_temperature,
            "cam_surface_temperature": t0 + state.cam_surface_temperature_rise,
            "tappet_surface_temperature": t0 + state.tappet_surface_temperature_rise,
            "film_temperature": t0 + state.film_temperature_rise_max,
            "friction_force": friction,
            "viscous_friction": state.viscous_friction * self.width,
            "friction_coefficient": state.friction_force / load if load > 0 else 0.0,
            "friction_power": abs(friction * sliding_speed),
        }
