"""
K_gamma from manufacturing tolerances
=====================================

Monte Carlo of the mesh load factor K_gamma (the heaviest planet's load over the mean): first the
seed paper's set built to pin position 20 um, runout 15 um and 10 um of backlash per mesh; then the
P95 of a simple set against its number of planets (3-7), rigid or with a floating sun, for four pin
position tolerances, beside the K_gamma tables of rating practice (docs/guide/tolerance.md).
"""

import matplotlib.pyplot as plt
import numpy as np

from epicycle import GearSet, SimpleDesign, Tolerance, Tolerances, k_gamma, preset, tolerance_study

paper = preset("ravigneaux-paper")
members = [b.name for b in paper.bodies if b.kind != "carrier"]
tol = Tolerances(pin_tangential={p: Tolerance(20e-6) for p in paper.planets},
                 pin_radial={p: Tolerance(20e-6) for p in paper.planets},
                 runout={b: Tolerance(15e-6) for b in members},
                 backlash={m.name: Tolerance(10e-6) for m in paper.meshes})
res = tolerance_study(paper, tol, samples=2000, seed=0)
for kind, s in res.statistics().items():
    print(f"{kind}: mean {s['mean']:.3f}, P95 {s['p95']:.3f} [{s['p95_ci'][0]:.3f}, {s['p95_ci'][1]:.3f}], "
          f"P99 {s['p99']:.3f}, max {s['max']:.3f}")
res.plot()
res.plot_cumulative()

# %%
# Against the number of planets: the simple set z = 30 / 24 / 78 (module 2 mm, 30 mm wide, ISO 6336
# mesh stiffness, bearings 1e8 N/m, 100 N/mm of line load per mesh) where it fits (N = 3, 4, 6), one
# sun and ring tooth more for N = 5 (31 / 24 / 79) and smaller planets for N = 7 (38 / 18 / 74: 24
# teeth would overlap). Pin position tolerance T, tangential and radial, on every planet (normal, T at
# 3 sigma); the sun rigid (w = 1) or floating (w = 0).
TEETH = {3: (30, 24, 78), 4: (30, 24, 78), 5: (31, 24, 79), 6: (30, 24, 78), 7: (38, 18, 74)}
TOLERANCES = (5e-6, 10e-6, 20e-6, 40e-6)
table = {}
for n, (zs, zp, zr) in TEETH.items():
    gs = GearSet.from_design(SimpleDesign(sun=zs, planet=zp, ring=zr, module=2e-3, planets=n, face_width=0.03))
    for w in (1.0, 0.0):
        g = gs.with_floating({"s": w})
        for t in TOLERANCES:
            pins = {p: Tolerance(t) for p in g.planets}
            r = tolerance_study(g, Tolerances(pin_tangential=pins, pin_radial=pins), samples=2000, seed=1)
            table[n, w, t] = r.statistics()["sp"]["p95"]

fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
ns = sorted(TEETH)
for ax, w in zip(axes, (1.0, 0.0), strict=True):
    for i, t in enumerate(TOLERANCES):
        ax.plot(ns, [table[n, w, t] for n in ns], "o-", color=f"C{i}", label=f"pin tolerance {t * 1e6:g} um")
    for src, style in zip(("AGMA", "ABS"), ("k--", "k:"), strict=True):
        vals = [next((v for s, v in k_gamma(n).items() if s.startswith(src) and "floating" not in s), np.nan)
                for n in ns]
        ax.plot(ns, vals, style, lw=1.2, label=f"{src} table")
    ax.set_title("sun rigid (w = 1)" if w == 1.0 else "sun floating (w = 0)", fontsize=10)
    ax.set_xlabel("number of planets N [-]")
    ax.grid(alpha=0.3)
axes[0].set_ylabel("P95 of K_gamma, sun-planet meshes [-]")
axes[0].legend(fontsize=7)
fig.suptitle("K_gamma P95 of a simple set built to a pin position tolerance, 2000 samples each", fontsize=10)
fig.tight_layout()

print("P95 of K_gamma (sun-planet), rigid / floating sun")
print("N  " + "  ".join(f"{t * 1e6:>9g} um" for t in TOLERANCES))
for n in ns:
    print(f"{n}  " + "  ".join(f"{table[n, 1.0, t]:5.3f}/{table[n, 0.0, t]:5.3f}" for t in TOLERANCES))
