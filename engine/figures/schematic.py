"""Paper Fig. 1: the geometry — walls, shear flow, a chain of touching spheres, its angles.

Left: the velocity-gradient plane (x up, y along the flow) with the two walls, the shear
profile v = γ̇x e_y and a chain at height x; right: the orientation p on the unit sphere with
θ from the vorticity axis z and φ in the x–y plane from x.  Schematic, no data but the
drawn coordinates.
"""
import math

import numpy as np

from chainslit.figures import style as st


def fig01(out, tiny=False, n=4, h=6.0, x=2.4, theta=70.0, phi=55.0):
    """Fig. 1: geometry and angles (chain of n spheres at height x, orientation theta, phi)."""
    from matplotlib.patches import Arc, Circle, FancyArrowPatch

    fig, ax = st.subplots(1, 2, "double", 3.0, gridspec_kw={"width_ratios": [1.5, 1]})
    a = ax[0]
    a.axhline(0, color="0.2", lw=2)
    a.axhline(h, color="0.2", lw=2)
    a.fill_between([-4.5, 4.5], -0.3, 0, color="0.85")
    a.fill_between([-4.5, 4.5], h, h + 0.3, color="0.85")
    for xv in np.linspace(0.5, h - 0.5, 6):
        a.annotate("", xy=(-3.6 + 0.35 * xv, xv), xytext=(-3.6, xv),
                   arrowprops={"arrowstyle": "->", "color": "0.45", "lw": 0.8})
    a.plot([-3.6, -3.6 + 0.35 * h], [0, h], color="0.45", lw=0.6, ls="--")
    a.text(-1.9, 0.55, r"$v = \dot\gamma x\, \hat e_y$", fontsize=8, color="0.3")
    c, s = math.cos(math.radians(phi)), math.sin(math.radians(phi))
    px, py = math.sin(math.radians(theta)) * c, math.sin(math.radians(theta)) * s
    centres = []
    for k in range(n):
        off = k - (n - 1) / 2
        cx, cy = 0.8 + off * py, x + off * px     # drawing: horizontal y, vertical x
        centres.append((cx, cy))
        a.add_patch(Circle((cx, cy), 0.5 * math.hypot(1, 0), fc="#9ecae1", ec="#08519c", lw=1))
    a.annotate("", xy=(0.8 + 1.6 * py, x + 1.6 * px), xytext=(0.8, x),
               arrowprops={"arrowstyle": "-|>", "color": "#d62728", "lw": 1.4})
    a.text(0.8 + 1.7 * py, x + 1.7 * px, r"$\mathbf{p}$", color="#d62728")
    a.annotate("", xy=(3.6, 0.15), xytext=(3.6, h - 0.15),
               arrowprops={"arrowstyle": "<->", "lw": 0.8})
    a.text(3.7, h / 2, "$H$", fontsize=9)
    lo = min(cy for _, cy in centres) - 0.5
    a.annotate("", xy=(2.6, 0.0), xytext=(2.6, lo), arrowprops={"arrowstyle": "<->", "lw": 0.6})
    a.text(2.7, lo / 2, r"$\epsilon d$", fontsize=8)
    a.text(-4.4, 0.1, "$x = 0$", fontsize=7, va="bottom")
    a.text(-4.4, h - 0.1, "$x = H$", fontsize=7, va="top")
    a.set_xlabel(r"$y$ (flow) $/ d$")
    a.set_ylabel(r"$x$ (velocity gradient) $/ d$")
    a.set_xlim(-4.5, 4.5)
    a.set_ylim(-0.4, h + 0.4)
    a.set_aspect("equal")
    a.set_title(f"chain of N = {n} touching spheres of diameter d", loc="left")
    b = ax[1]
    b.add_patch(Circle((0, 0), 1, fill=False, ec="0.5", lw=0.8))
    # oblique projection: z up, x to the lower left, y to the right
    def proj(v):
        return np.array([v[1] - 0.45 * v[0], v[2] - 0.35 * v[0]])
    for vec, lab in (((1.3, 0, 0), "$x$"), ((0, 1.3, 0), "$y$"), ((0, 0, 1.3), "$z$")):
        q = proj(vec)
        b.add_patch(FancyArrowPatch((0, 0), tuple(q), arrowstyle="-|>", mutation_scale=8,
                                    color="0.2", lw=0.9))
        b.text(*(q * 1.08), lab)
    th, ph = math.radians(theta), math.radians(phi)
    pv = np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
    q = proj(pv)
    b.add_patch(FancyArrowPatch((0, 0), tuple(q), arrowstyle="-|>", mutation_scale=9,
                                color="#d62728", lw=1.4))
    b.text(*(q * 1.1), r"$\mathbf{p}$", color="#d62728")
    foot = proj([pv[0], pv[1], 0.0])
    b.plot([q[0], foot[0]], [q[1], foot[1]], ":", color="0.4", lw=0.8)
    b.plot([0, foot[0]], [0, foot[1]], ":", color="0.4", lw=0.8)
    arc_t = [proj([0.35 * math.sin(u) * math.cos(ph), 0.35 * math.sin(u) * math.sin(ph),
                   0.35 * math.cos(u)]) for u in np.linspace(0, th, 20)]
    b.plot(*np.array(arc_t).T, color="#2ca02c", lw=1)
    b.text(*(arc_t[10] + [0.04, 0.04]), r"$\theta$", color="#2ca02c")
    arc_p = [proj([0.45 * math.cos(u), 0.45 * math.sin(u), 0.0]) for u in np.linspace(0, ph, 20)]
    b.plot(*np.array(arc_p).T, color="#1f77b4", lw=1)
    b.text(*(arc_p[10] + [0.0, -0.14]), r"$\varphi$", color="#1f77b4")
    b.add_patch(Arc((0, 0), 0.01, 0.01))
    b.set_xlim(-1.3, 1.5)
    b.set_ylim(-1.2, 1.5)
    b.set_aspect("equal")
    b.axis("off")
    b.set_title(r"$\mathbf{p} = (\sin\theta\cos\varphi,\ \sin\theta\sin\varphi,\ \cos\theta)$",
                fontsize=8)
    rows = [(k + 1, cy, cx) for k, (cx, cy) in enumerate(centres)]
    text = st.caption(1, "geometry", "Walls at x = 0 and x = H, shear v = γ̇x e_y (x: velocity "
                      "gradient, y: flow, z: vorticity); a rigid chain of N touching spheres "
                      "with centre at height x, orientation p, gap ε d to the nearer wall; θ is "
                      "the angle of p from z, φ that of its projection on the x–y plane from x "
                      "(the paper's Fig. 1, docs/contract.md). The CSV holds the drawn sphere "
                      "centres.",
                      [("N (drawn)", n), ("H/d (drawn)", h), ("x/d (drawn)", x),
                       ("θ, φ (drawn)", f"{theta:g}°, {phi:g}°")], [],
                      ["Schematic: the frame and angles are those of the paper's Fig. 1."])
    return st.save(fig, out, "fig01_geometry", ("sphere", "x_over_d", "y_over_d_drawing"),
                   rows, text)
