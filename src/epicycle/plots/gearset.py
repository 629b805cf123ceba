"""A schematic of a gear set drawn from its GearSet: what a reader needs before any result.

The face view in the carrier frame (the frame of the model, docs/model.md 4): every gear as its
pitch circle, radius r = r_b / cos(alpha) (base radius r_b, pressure angle alpha; the base radius
of a lumped gear without a pressure angle), central gears at the origin, each planet's gears at
its pin (pin_radius, pin_angle_deg), the carrier as spokes to the pins and a dashed circle
through them, each mesh as a short bar at the contact point of its two pitch circles. Every gear
is labelled with its name and tooth count z, every central member and the carrier with its role
at the operating point: input (operating.input, with its speed [r/min] and torque [N m]), held
(operating.held), output (operating.balance, whose torque balances the power) or free.

Meshing pitch circles touch: the centre distance of an external pair is r_a + r_b, of an internal
pair r_ring - r_planet, which ``gear_layout`` returns for a test to check against the tooth
counts (for standard gears r = m z / 2).
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from .modes import CARRIER_COLOUR, CENTRAL_COLOURS, PLANET_COLOURS

if TYPE_CHECKING:  # pragma: no cover
    from ..model import GearSet


@dataclass(frozen=True)
class GearDrawing:
    """One gear as drawn: name, its body and the body's kind, centre (x, y) [m] in the carrier
    frame, pitch radius [m], tooth count (0: a lumped gear without teeth) and internal teeth."""

    name: str
    body: str
    kind: str
    centre: tuple[float, float]
    radius: float
    teeth: int
    internal: bool


def pitch_radius(base_radius: float, pressure_angle_deg: float) -> float:
    """Pitch radius [m] from the base radius [m] and the pressure angle [deg]."""
    return base_radius / math.cos(math.radians(pressure_angle_deg))


def gear_layout(gs: GearSet) -> list[GearDrawing]:
    """Every gear of ``gs`` as drawn (module docstring), in the set's order.

    Parameters
    ----------
    gs : GearSet
        The gear set.

    Returns
    -------
    list of GearDrawing
        Name, body, body kind, centre [m], pitch radius [m], teeth and internal flag of each gear.
    """
    out = []
    for g in gs.gears:
        body = gs.body(g.body)
        centre = body.pin if body.kind == "planet" else (0.0, 0.0)
        out.append(GearDrawing(g.name, g.body, body.kind, centre, pitch_radius(g.base_radius, g.pressure_angle_deg),
                               int(g.teeth), bool(g.internal)))
    return out


def member_roles(gs: GearSet) -> dict[str, str]:
    """The role of every central member and the carrier at the operating point.

    Parameters
    ----------
    gs : GearSet
        The gear set.

    Returns
    -------
    dict of str to str
        Body name -> "input", "held", "output" (the member whose torque balances the power) or "free".
    """
    op = gs.operating
    roles = {}
    for b in gs.bodies:
        if b.kind == "planet":
            continue
        roles[b.name] = ("input" if b.name == op.input else "held" if b.name == op.held
                         else "output" if b.name == op.balance else "free")
    return roles


def _z(d: GearDrawing) -> str:
    return f"z = {d.teeth}" if d.teeth else "z not given"


def _planet_gears(layout: list[GearDrawing]) -> dict[str, list[GearDrawing]]:
    out: dict[str, list[GearDrawing]] = {}
    for d in layout:
        if d.kind == "planet":
            out.setdefault(d.body, []).append(d)
    return out


def _role_text(gs: GearSet, name: str, role: str) -> str:
    op = gs.operating
    if role == "input":
        torque = op.torques.get(name)
        return f"input, {op.speed_rpm:g} r/min" + (f", {torque:g} N m" if torque is not None else "")
    if role == "output":
        return "output (torque balances the power)"
    return role


def plot_gearset(gs: GearSet, title: str | None = None) -> Figure:
    """The schematic of ``gs`` (module docstring): face view in the carrier frame and a legend of
    the members with their roles and tooth counts.

    Parameters
    ----------
    gs : GearSet
        The gear set.
    title : str, optional
        The figure's title (default: the set's name and description).

    Returns
    -------
    matplotlib.figure.Figure
        The figure (never shown).
    """
    layout = gear_layout(gs)
    roles = member_roles(gs)
    fig, (ax, legend) = plt.subplots(1, 2, figsize=(11.5, 6.2), gridspec_kw={"width_ratios": [1.25, 1]})
    central = [b.name for b in gs.bodies if b.kind == "central"]
    stems = list(dict.fromkeys(b.name.rstrip("0123456789") for b in gs.bodies if b.kind == "planet"))

    def colour(d: GearDrawing) -> str:
        if d.kind == "central":
            return CENTRAL_COLOURS[central.index(d.body) % len(CENTRAL_COLOURS)]
        return PLANET_COLOURS[stems.index(d.body.rstrip("0123456789")) % len(PLANET_COLOURS)]

    outer = max(d.radius + math.hypot(*d.centre) for d in layout)
    pins = {b.name: b for b in gs.bodies if b.kind == "planet"}
    for b in pins.values():  # the carrier: spokes to the pins, a circle through them
        px, py = b.pin
        ax.plot([0, px], [0, py], color=CARRIER_COLOUR, lw=2.2, alpha=0.55, zorder=1)
        ax.plot(px, py, "o", color=CARRIER_COLOUR, ms=4, zorder=4)
    for radius in sorted({round(b.pin_radius, 9) for b in pins.values()}):
        ax.add_patch(Circle((0, 0), radius, fill=False, ls=":", lw=1.0, color=CARRIER_COLOUR, zorder=1))
    for d in layout:
        ax.add_patch(Circle(d.centre, d.radius, fill=False, lw=3.0 if d.internal else 1.6, color=colour(d),
                            zorder=2))
    by_name = {d.name: d for d in layout}
    for m in gs.meshes:  # a bar at the contact point of the two pitch circles
        ga, gb = by_name[m.gear_a], by_name[m.gear_b]  # gear_a is the external gear
        dx, dy = gb.centre[0] - ga.centre[0], gb.centre[1] - ga.centre[1]
        dist = math.hypot(dx, dy)
        if dist == 0:
            continue
        ux, uy = dx / dist, dy / dist
        sign = -1.0 if gb.internal else 1.0
        px, py = ga.centre[0] + ux * ga.radius * sign, ga.centre[1] + uy * ga.radius * sign
        h = 0.035 * outer
        ax.plot([px - uy * h, px + uy * h], [py + ux * h, py - ux * h], color="k", lw=1.4, zorder=3)
    for body, gears in _planet_gears(layout).items():  # one label per planet: its gears' teeth, 'z = 18/18'
        teeth = "z = " + "/".join(str(d.teeth) for d in gears) if all(d.teeth for d in gears) else "z -"
        ax.annotate(f"{body}\n{teeth}", gears[0].centre, ha="center", va="center", fontsize=7, zorder=5)
    for k, d in enumerate(x for x in layout if x.kind != "planet"):  # central gears: labels outside
        ang = math.radians(100 + 28 * k)
        ax.annotate(f"{d.name} ({_z(d)})", (d.radius * math.cos(ang), d.radius * math.sin(ang)),
                    xytext=(1.18 * outer * math.cos(ang), 1.18 * outer * math.sin(ang)), fontsize=8,
                    color=colour(d), ha="center", arrowprops=dict(arrowstyle="-", color=colour(d), lw=0.7), zorder=5)
    ax.set_xlim(-1.45 * outer, 1.45 * outer)
    ax.set_ylim(-1.45 * outer, 1.45 * outer)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (carrier frame)")
    ax.set_ylabel("y [m] (carrier frame)")
    ax.grid(alpha=0.2)
    ax.set_title("pitch circles; black bars: meshes; grey: carrier and pins", fontsize=9)

    legend.axis("off")
    lines = []
    for b in gs.bodies:
        if b.kind == "planet":
            continue
        gear_teeth = [f"{d.name} {_z(d)}" for d in layout if d.body == b.name]
        what = "carrier" if b.kind == "carrier" else ("ring (internal teeth)" if any(
            d.internal for d in layout if d.body == b.name) else "central gear")
        lines.append(f"{b.name}: {what}{'; ' + ', '.join(gear_teeth) if gear_teeth else ''}\n    {_role_text(gs, b.name, roles[b.name])}")
    planets = _planet_gears(layout)
    for stem in stems:
        bodies = [name for name in planets if name.rstrip("0123456789") == stem]
        names = ", ".join(f"{d.name} {_z(d)}" for d in planets[bodies[0]])
        lines.append(f"planets {', '.join(bodies)}: {len(bodies)} on the carrier; gears {names}")
    lines.append("(a face view: gears in different planes along the axis overlap)")
    lines.append("meshes: " + ", ".join(sorted({m.kind for m in gs.meshes})) + f" ({len(gs.meshes)} in all)")
    legend.text(0.0, 1.0, "\n".join(lines), va="top", ha="left", fontsize=8.5, family="monospace",
                transform=legend.transAxes)
    fig.suptitle(textwrap.fill(title or f"{gs.name}: {gs.description}", 120), fontsize=10)
    fig.tight_layout()
    return fig
