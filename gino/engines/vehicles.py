"""Vehicle profiles: the constraints a kind of carrier implies (``[processing] vehicle``).

A land vehicle tells the filter more than its sensors do: wheels on a road do not slide
sideways or lift off (the non-holonomic constraint, NHC), and a vehicle that stands
still stands still (zero-velocity and zero-angular-rate updates, ZUPT/ZARU, in the
static windows detected from the IMU).  A profile switches on the constraints its kind
of carrier obeys, with sigmas that fit it; any ``[processing]`` key the run file sets
itself wins over the profile.  ``none`` (the default) sets nothing, so a run without a
profile behaves as before profiles existed.

Odometers: GINO reads no wheel-speed data yet, so no profile can use one.

==============  ==============================================================================
profile         constraints
==============  ==============================================================================
car             NHC 0.1 m/s with its boresight and pitch compliance (squat and dive on the
                suspension) estimated, ZUPT 0.01 m/s and ZARU at stops
van             as car, NHC 0.15 m/s (more body roll and pitch on the suspension)
rail-trolley    NHC 0.02 m/s (the rails hold it), boresight, ZUPT and ZARU
survey-cart     NHC 0.05 m/s (a pushed cart on firm ground), boresight, ZUPT and ZARU
pedestrian      no NHC (a backpack or a handheld sensor turns against the walking
                direction); ZUPT 0.02 m/s when standing, no ZARU (the body sways)
==============  ==============================================================================
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from ..errors import RunFileError


@dataclass(frozen=True)
class VehicleProfile:
    """The ``[processing]`` defaults of one kind of carrier.

    Attributes
    ----------
    name : str
        The run-file value (``[processing] vehicle``).
    label : str
        How the GUI names it.
    defaults : dict
        ``[processing]`` key -> value the profile implies.
    """

    name: str
    label: str
    defaults: dict


def _land(nhc_sd_mps: float, suspension: bool) -> dict:
    """A land vehicle's constraints; ``suspension``: its body pitches on springs when it
    speeds up or brakes (the NHC pitch compliance)."""
    return {"nhc": True, "nhc_sd_mps": nhc_sd_mps, "nhc_boresight": True,
            "nhc_pitch_compliance": suspension, "zupt": True, "zupt_sd_mps": 0.01,
            "zaru": True}


PROFILES: dict[str, VehicleProfile] = {p.name: p for p in (
    VehicleProfile("none", "No profile (only the run file's settings)", {}),
    VehicleProfile("car", "Car", _land(0.1, True)),
    VehicleProfile("van", "Van", _land(0.15, True)),
    VehicleProfile("rail-trolley", "Rail trolley", _land(0.02, False)),
    VehicleProfile("survey-cart", "Survey cart", _land(0.05, False)),
    VehicleProfile("pedestrian", "Pedestrian / backpack",
                   {"nhc": False, "zupt": True, "zupt_sd_mps": 0.02, "zaru": False}),
)}
VEHICLES = tuple(PROFILES)


def _profile(name: str) -> VehicleProfile:
    if name not in PROFILES:
        raise RunFileError(f"processing.vehicle: unknown profile {name!r}; choose one of "
                           f"{', '.join(VEHICLES)}")
    return PROFILES[name]


def with_profile(processing: Mapping) -> dict:
    """A ``[processing]`` table with the defaults of its ``vehicle`` profile filled in
    (keys it sets itself are kept): what the engine will use (the GUI shows it)."""
    return {**_profile(processing.get("vehicle", "none")).defaults, **processing}


def apply_profile(opts):
    """Options (:class:`gino.engines.eskf.EskfOptions`) with the profile's values where the
    run file gave no key (:meth:`gino.settings.Options.given`)."""
    given = opts.given()
    changes = {k: v for k, v in _profile(opts.vehicle).defaults.items() if k not in given}
    return opts.replace(**changes) if changes else opts
