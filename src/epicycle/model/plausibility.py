"""Plausibility checks: lumped data that disagree with the gears' design data by a large factor.

A wrong unit is the commonest mistake in a gear-set file (a planet's 426 g typed as 426 kg, a
stiffness in N/mm, a backlash in mm), and such a set loads, assembles and runs. These checks
compare each lumped value with what the set's own gear data imply and report the values that are
more than PLAUSIBLE_FACTOR (limits.py, 10) times off, one line each with the key and the expected
order of magnitude. They are warnings, not errors: ``check_plausibility(gs)`` returns them (an
empty tuple for a plausible set) and leaves printing to the caller; ``strict=True`` raises the
first as a ModelError instead (the CLI's --strict). Nothing else calls them: loading, assembling
and simulating never warn.

Checks (docs/design.md):

* mass: a body whose gears all have a face width against the steel (or given-material) disks of
  its gears: an external gear a disk of its reference radius r, m = rho pi r^2 b; a ring an
  annulus from r to r_f + s_R (s_R = rim_thickness, 3 m by default), m = rho pi (r_o^2 - r^2) b;
* inertia: J of every body with a gear against m k^2, k the radius of gyration of that shape,
  r / sqrt(2) for a disk and r for a ring (r the largest reference radius on the body, r_b / cos
  alpha for a lumped gear);
* mesh stiffness: the mean of a mesh not derived from the geometry (harmonic, table) whose gears
  have teeth and a module, against ISO 6336-1's c_gamma_alpha b (stiffness/iso6336.py) at the
  zero-backlash centre distance; without a face width, against c_gamma_alpha times a face width of
  10 modules (a typical b / m), so the band is that of b from 1 to 100 modules;
* backlash: a play 2 b (or j_wt, or a thickness allowance) larger than the module;
* a stiffness derived from the geometry with ``transition = 0``: its instant steps make the peaks
  of a simulation depend on the time step (stiffness/geometric.py);
* design data: a module outside 0.05 to 100 mm or a face width outside 0.5 to 200 modules
  (design_rules.unit_slip, naming the likely unit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import EpicycleError, ModelError
from ..gears.involute import mesh_geometry
from ..limits import PLAUSIBLE_FACTOR
from ..stiffness.geometric import DEFAULT_TRANSITION
from ..stiffness.iso6336 import iso6336_wave
from .design import DEFAULT_RIM
from .design_rules import unit_slip
from .gearset import GearSet
from .parts import Gear

TYPICAL_FACE_WIDTH = 10.0  # face width in modules when a gear gives none (the stiffness check)


@dataclass(frozen=True)
class Plausibility:
    """One implausible value of a gear set, against what its design data imply.

    Parameters
    ----------
    key : str
        The key, dotted as in the TOML (e.g. "bodies.s.mass").
    value : float
        Its value [the key's unit].
    expected : float
        What the design data imply [the key's unit].
    message : str
        One line naming the key, the value and the expected range.
    """

    key: str
    value: float
    expected: float
    message: str


def _off(value: float, expected: float, factor: float = PLAUSIBLE_FACTOR) -> bool:
    return expected > 0.0 and not (expected / factor <= value <= expected * factor)


def _gear_mass(g: Gear) -> float:
    geo = g.geometry()
    b, rho, r = float(g.face_width), g.material.density, geo.reference_radius  # type: ignore[arg-type]
    if g.internal:
        r_o = geo.root_radius + (DEFAULT_RIM * g.module if g.rim_thickness is None else float(g.rim_thickness))
        return rho * math.pi * (r_o**2 - r**2) * b
    return rho * math.pi * r * r * b


def _reference_radius(g: Gear) -> float:
    return g.module * g.teeth / 2.0 if g.has_geometry else g.base_radius / math.cos(math.radians(g.pressure_angle_deg))


def _gears(gs: GearSet) -> list[Plausibility]:
    out = []
    for g in gs.gears:
        if not g.has_geometry:
            continue
        width = TYPICAL_FACE_WIDTH * g.module if g.face_width is None else float(g.face_width)
        slip = unit_slip(g.module, width, flags=(f"gears.{g.name}.module", f"gears.{g.name}.face_width"))
        if slip:
            key = slip.partition(" = ")[0]
            value, expected = (g.module, 0.01) if key.endswith("module") else (width, TYPICAL_FACE_WIDTH * g.module)
            out.append(Plausibility(key, value, expected, slip))
    return out


def _bodies(gs: GearSet) -> list[Plausibility]:
    out = []
    for body in gs.bodies:
        gears = [g for g in gs.gears if g.body == body.name]
        if not gears:
            continue
        if all(g.has_geometry and g.face_width is not None for g in gears):
            est = sum(_gear_mass(g) for g in gears)
            if _off(body.mass, est):
                what = ", ".join(f"{g.name}: d = {2e3 * _reference_radius(g):.4g} mm, b = {1e3 * g.face_width:.4g} mm"  # type: ignore[operator]
                                 for g in gears)
                out.append(Plausibility(f"bodies.{body.name}.mass", body.mass, est, (
                    f"bodies.{body.name}.mass = {body.mass:.4g} kg: the steel disk of its gears ({what}) is {est:.3g} kg; "
                    f"expected {est / PLAUSIBLE_FACTOR:.2g} to {est * PLAUSIBLE_FACTOR:.2g} kg (a unit slip?)")))
        big = max(gears, key=_reference_radius)
        r = _reference_radius(big)
        k2 = r * r if big.internal else 0.5 * r * r
        est = body.mass * k2
        if _off(body.inertia, est):
            shape = "a ring" if big.internal else "a disk"
            out.append(Plausibility(f"bodies.{body.name}.inertia", body.inertia, est, (
                f"bodies.{body.name}.inertia = {body.inertia:.4g} kg m^2: with mass {body.mass:.4g} kg, {shape} of "
                f"gear {big.name} (radius {1e3 * r:.4g} mm) has about {est:.3g} kg m^2; expected "
                f"{est / PLAUSIBLE_FACTOR:.2g} to {est * PLAUSIBLE_FACTOR:.2g} kg m^2 (mass or inertia in another unit?)")))
    return out


def _meshes(gs: GearSet) -> list[Plausibility]:
    out = []
    for m in gs.meshes:
        ga, gb = gs.gear(m.gear_a), gs.gear(m.gear_b)
        if not (ga.has_geometry and gb.has_geometry):
            continue
        module = ga.module
        model = m.stiffness_model
        if not model.needs_geometry:
            try:
                geom = mesh_geometry(ga.geometry(), gb.geometry())
                widths = [g.face_width for g in (ga, gb) if g.face_width is not None]
                b = min(widths) if len(widths) == 2 else TYPICAL_FACE_WIDTH * module
                iso = iso6336_wave(geom, float(b)).mean
            except EpicycleError:  # gears that cannot mesh: the assembly says why
                iso = 0.0
            k = model.mean_stiffness()
            factor = PLAUSIBLE_FACTOR if len(widths) == 2 else PLAUSIBLE_FACTOR * TYPICAL_FACE_WIDTH
            if iso and _off(k, iso, factor):
                width = (f"b = {1e3 * b:.4g} mm" if len(widths) == 2
                         else f"at b = {TYPICAL_FACE_WIDTH:g} modules: no face_width given")
                key = f"meshes.{m.name}.stiffness" + ("" if isinstance(m.stiffness, (int, float)) else ".values")
                out.append(Plausibility(key, k, iso, (
                    f"{key}: mean {k:.4g} N/m; ISO 6336-1 gives {iso:.3g} N/m for these gears ({width}); expected "
                    f"{iso / factor:.2g} to {iso * factor:.2g} N/m (N/mm for N/m?)")))
        if getattr(model, "transition", None) == 0.0 and not getattr(model, "first_harmonic_only", False):
            key = f"meshes.{m.name}.stiffness.transition"
            out.append(Plausibility(key, 0.0, DEFAULT_TRANSITION, (
                f"{key} = 0: the {model.kind} stiffness keeps its instant steps, so peaks (dynamic factor, DTE range, "
                f"LSC maximum) depend on the time step; a transition of {DEFAULT_TRANSITION:g} base pitches "
                "(the default) makes them converge")))
        plays = [("backlash", 2.0 * m.backlash, "the play 2 b"),
                 ("circumferential_backlash", m.circumferential_backlash or 0.0, "the play")]
        for field, play, what in plays:
            if play > module:
                v = getattr(m, field)
                out.append(Plausibility(f"meshes.{m.name}.{field}", v, 0.05 * module, (
                    f"meshes.{m.name}.{field} = {v:.4g} m: {what} {1e3 * play:.4g} mm exceeds the module "
                    f"{1e3 * module:.4g} mm; a backlash is of order 0.01 to 0.1 module (mm for m?)")))
    for g in gs.gears:
        if g.thickness_allowance is not None and abs(g.thickness_allowance) > g.module:
            out.append(Plausibility(f"gears.{g.name}.thickness_allowance", g.thickness_allowance, -0.05 * g.module, (
                f"gears.{g.name}.thickness_allowance = {g.thickness_allowance:.4g} m: larger than the module "
                f"{1e3 * g.module:.4g} mm; an allowance is of order 0.01 to 0.1 module (mm for m?)")))
    return out


def check_plausibility(gs: GearSet, strict: bool = False) -> tuple[Plausibility, ...]:
    """The implausible values of ``gs`` (module docstring), in the order of the TOML.

    Parameters
    ----------
    gs : GearSet
        The gear set.
    strict : bool
        Raise a ModelError on the first implausible value instead of returning it.

    Returns
    -------
    tuple of Plausibility
        Empty when nothing is implausible.
    """
    found = tuple(_gears(gs) + _bodies(gs) + _meshes(gs))
    if strict and found:
        raise ModelError(f"{found[0].message} (strict: {len(found)} implausible value{'s' if len(found) > 1 else ''})")
    return found
