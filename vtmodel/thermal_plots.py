"""Figures of the coupled runs with heat (``contact_options={"thermal": True}``), from results objects or files.

:func:`thermal_cycle_figure`: the temperatures of the contact along the cam cycle at one engine speed, the loaded
samples only (:meth:`vtmodel.results.Results.loaded_mask`: EHL-active, at least 5 % of the peak contact force);
:func:`thermal_comparison_figure`: the friction of an isothermal and a thermal run of the same speed. Angles in
degrees of camshaft from the nose; each plotted line carries the channel name as its ``gid``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from contact.errors import ParameterError

from .plots import pyplot, save_pyplot_figure

TEMPERATURE_UNITS = ("degC", "K")
#: (channel, label) of the absolute temperatures in the upper panel.
SURFACE_CHANNELS = (
    ("cam_surface_temperature", "cam surface"),
    ("tappet_surface_temperature", "tappet surface"),
    ("film_temperature", "film (mean over its thickness)"),
)


def _degrees(cam_angle):
    return (np.degrees(np.asarray(cam_angle, dtype=float)) + 180.0) % 360.0 - 180.0


def _loaded(results, name, mask):
    """The channel on the loaded samples, NaN elsewhere (so a line breaks outside the loaded window)."""
    return np.where(mask, np.asarray(results.channel(name), dtype=float), np.nan)


def _title(results, what):
    engine = results.metadata.get("engine") or "valve train"
    rpm = results.metadata.get("engine_speed_rpm")
    speed = f" at {float(rpm):.0f} rpm" if rpm is not None else ""
    return f"{engine}{speed}: {what}"


def _window(deg, mask):
    """x limits around the loaded samples [deg]."""
    if not mask.any():
        return None
    lo, hi = float(deg[mask].min()), float(deg[mask].max())
    pad = max(2.0, 0.05 * (hi - lo))
    return lo - pad, hi + pad


def _margin(results, critical_temperature):
    """The run's scuffing margin (with ``critical_temperature`` [K] if given), None without its lubricant."""
    from dataclasses import replace

    from contact import validation as check

    from .thermal_summary import lubricant_of, scuffing_margin

    try:
        lubricant = lubricant_of(results)
    except ParameterError:
        if critical_temperature is None:
            return None
        raise
    if critical_temperature is not None:
        critical = check.in_range("critical_temperature", critical_temperature, "K", 300.0, 1000.0)
        lubricant = replace(lubricant, scuffing_temperature=critical)
    return scuffing_margin(results, lubricant)


def thermal_cycle_figure(results, path, *, unit: str = "degC", load_fraction: float = 0.05,
                         critical_temperature: float | None = None) -> Path:
    """Flash temperature, both surface temperatures and the film temperature against cam angle; writes a PNG.

    Upper panel: ``cam_surface_temperature``, ``tappet_surface_temperature`` and ``film_temperature`` in ``unit``
    (``"degC"`` or ``"K"``) with Blok's critical temperature as a dashed line (``critical_temperature`` [K];
    default the run's ``Lubricant.scuffing_temperature``; omitted, with the margin, if the run's metadata hold no
    lubricant) and Blok's margin (:func:`vtmodel.thermal_summary.scuffing_margin`, over the whole run). Lower panel: the
    ``flash_temperature`` rise [K]. Only samples of ``results.loaded_mask(load_fraction)`` are drawn.
    """
    from contact import validation as check

    check.choice("unit", unit, TEMPERATURE_UNITS)
    for name, _ in (*SURFACE_CHANNELS, ("flash_temperature", "")):
        if name not in results.channel_names:
            raise ParameterError(f"results channel {name!r}", None, "", "a run with contact_options={'thermal': True}")
    mask = results.loaded_mask(load_fraction)
    margin = _margin(results, critical_temperature)
    offset = 273.15 if unit == "degC" else 0.0
    label_unit = "C" if unit == "degC" else "K"
    deg = _degrees(results.cam_angle)
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8.0, 6.5), sharex=True, height_ratios=(3, 2))
    # Blok's postulate makes the two surface temperatures equal: the cam's line is drawn wide beneath the tappet's
    for (name, label), width in zip(SURFACE_CHANNELS, (4.0, 1.5, 1.5), strict=True):
        top.plot(deg, _loaded(results, name, mask) - offset, label=label, gid=name, lw=width,
                 alpha=0.45 if width > 2 else 1.0)
    if margin is not None:
        critical = margin.critical_temperature
        top.axhline(critical - offset, color="tab:red", ls="--", lw=1.0, gid="scuffing_temperature",
                    label=f"Blok critical (scuffing) {critical - offset:.0f} {label_unit}")
        top.annotate(f"Blok scuffing margin {margin.margin:+.1f} K at {math.degrees(margin.angle):+.1f} deg "
                     f"(bulk {margin.bulk_temperature - offset:.1f} {label_unit})", (0.02, 0.84),
                     xycoords="axes fraction", fontsize=8, color="tab:red")
    top.set_ylabel(f"temperature [{label_unit}]")
    top.legend(fontsize=8, loc="best")
    top.grid(alpha=0.3)
    top.set_title(_title(results, f"contact temperatures, loaded samples (>= {100 * load_fraction:g} % peak load)"),
                  fontsize=10)
    flash = _loaded(results, "flash_temperature", mask)
    bottom.plot(deg, flash, color="tab:purple", gid="flash_temperature",
                label="flash temperature (larger surface rise)")
    if np.isfinite(flash).any():
        i = int(np.nanargmax(flash))
        bottom.plot([deg[i]], [flash[i]], "o", color="tab:purple", ms=4, gid="flash_temperature_max")
        bottom.annotate(f"{flash[i]:.1f} K at {deg[i]:+.1f} deg", (deg[i], flash[i]), textcoords="offset points",
                        xytext=(8, -4), fontsize=8)
    bottom.set_ylabel("flash temperature rise [K]")
    bottom.set_xlabel("cam angle from the nose [deg]")
    bottom.legend(fontsize=8, loc="best")
    bottom.grid(alpha=0.3)
    limits = _window(deg, mask)
    if limits is not None:
        bottom.set_xlim(*limits)
    return save_pyplot_figure(fig, path)


def thermal_comparison_figure(isothermal, thermal, path, *, load_fraction: float = 0.05) -> Path:
    """Friction force and its viscous part [N] against cam angle, isothermal and thermal, on the loaded samples
    of each run; writes a PNG. Lines' ``gid``: ``"<channel>:isothermal"`` and ``"<channel>:thermal"``."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8.0, 4.5))
    limits = []
    for results, which, colour in ((isothermal, "isothermal", "tab:blue"), (thermal, "thermal", "tab:red")):
        mask = results.loaded_mask(load_fraction)
        deg = _degrees(results.cam_angle)
        for name, style, label in (("friction_force", "-", "friction force"),
                                   ("viscous_friction", "--", "viscous friction")):
            ax.plot(deg, _loaded(results, name, mask), style, color=colour, gid=f"{name}:{which}",
                    label=f"{label}, {which}")
        window = _window(deg, mask)
        if window is not None:
            limits.append(window)
    if limits:
        ax.set_xlim(min(w[0] for w in limits), max(w[1] for w in limits))
    ax.set_xlabel("cam angle from the nose [deg]")
    ax.set_ylabel("force [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(_title(thermal, "cam-tappet friction, isothermal and with heat (loaded samples)"), fontsize=10)
    return save_pyplot_figure(fig, path)


__all__ = ["SURFACE_CHANNELS", "TEMPERATURE_UNITS", "thermal_comparison_figure", "thermal_cycle_figure"]
