"""The dashboard's guide: what each tab shows and what its quantities mean (also in the
README, section "The dashboard")."""

GUIDE = """\
### What each tab shows
- **Orbit explorer**: one chain released at height x0 with orientation (θ0, φ0) (θ from the
  vorticity axis z, φ in the flow-gradient plane x–y from x). Curves against γ̇t: θ, φ, the
  components of p, the **chain gap ε** (the smallest sphere–wall gap, log scale), the centre
  height **x** (the drift across the slit), and the stresslet S_xy, S1, S2. The drawing shows
  the chain to scale at the time of the lower slider. **Keep for comparison** overlays up to
  five orbits. The summary gives the **period T** (p returns to itself; the configuration
  repeats after T/2), **ε_min**, the smallest gap along the orbit, and the **S3 check**: the
  rotation by π about the wall normal with the flow reversed maps every orbit onto its own
  time reverse, so an orbit is symmetric in time about each crossing of the flow–vorticity
  plane (p_x = 0) and consecutive crossings are exactly T/2 apart; the summary shows the
  orbit's deviation from that symmetry and T from the half period. A chain along z
  log-rolls: it is a fixed point, φ is undefined, and the stresslet is constant. A **wall
  contact model** (for systems with a mobility table) keeps the spheres off the walls: a
  hard core of δ or an exponential repulsion; red dots on the gap panel mark where its
  force acts, and a chain that touches no longer returns to its orbit exactly.
- **Period distribution** (paper Fig. 6): the periods of an ensemble of chains started from
  random heights and orientations; the dashed lines are the free-space Jeffery periods **T∞**.
- **Stress decay** (Figs. 15–17): the mean stresslet of that ensemble after the shear
  starts, with its standard error (grey band): S_xy, **N1 ∝ ⟨S1⟩ = ⟨S_yy − S_xx⟩** and
  **N2 ∝ ⟨S2⟩ = ⟨S_xx − S_zz⟩**. The oscillations decay because the periods differ (phase
  mixing). S1 and S2 vanish at t = 0 and on time average by the flow-reversal symmetry.
  S_xz and S_yz (paper Fig. 13) vanish in the mean by the reflection symmetry z → −z, so
  they are not plotted.
- **Confinement summary** (Figs. 18–19): ⟨S_xy⟩ at t = 0 and at long times, and the first
  N1/N2 oscillation amplitudes (max − min, as the paper defines them), over N ⟨S_sphere⟩
  (⟨S_sphere⟩: the mean stresslet of a free sphere in the same slit), against H/(N d).
  Either every table that exists, or a **sweep** of slits you choose; a sweep builds the
  coarse tables it lacks first.
- **Table explorer**: the tabulated coefficients — any response over (θ, φ) at a height
  (grey: the chain would overlap a wall), and each stored body-frame function over the
  height (or log gap) and the tilt cosine c = p_x.
- **Speed–accuracy**: cost per call against the measured error of every model
  (`chainslit bench`).
- **Calculator**: U, U′ = U − x e_y, Ω, S, S1, S2 of one configuration from any model
  (free, superposition, slit-fts, slit-multipole with its order L), the call's cost, and
  the model's measured error in the benchmark scene of the same N nearest in H/d (none is
  quoted for an N the model was not measured on).
- **Brownian chains**: Brownian dynamics at Péclet number Pe = γ̇/D_r⁰ (beyond the paper):
  the transient stresses, the steady height and tilt distributions and ⟨p_x p_y⟩ against
  height.

### Ambient flow
The Orbit explorer, Stress decay and Brownian chains offer simple shear (the paper's) or
plane Poiseuille flow between walls at rest (beyond the paper). In Poiseuille flow the unit
of time, and of Pe, is the wall shear rate γ̇_w; chains near the centre barely rotate. It
needs a table holding the Poiseuille drive (the app's builds hold both drives). The Orbit
explorer adds the chain's mean axial velocity; Stress decay shows the channel's flow-rate
change per unit volume fraction, (ΔQ/Q₀)/φ, in its top row; Brownian chains adds the
flow-rate change, the mean axial velocity and the axial dispersion.

### Systems and tables
Any N = 1–8 and any H/d > 1 (type it; the list offers the tables that exist), or no walls
(H/d = 100). Every view names the table it uses: model, nodes and its measured or
certified error. When none exists, **Build coarse table** builds a 32 × 40-node slit-fts
table (seconds for N ≤ 2, about a minute for N = 5) that the views use at once; the
default-resolution table follows in the background and replaces it.

### Units
Lengths in sphere diameters d, time as γ̇t, velocities in γ̇d, Ω in γ̇, stresslets over
S∞ = 5π/12 ηγ̇d³ (the free sphere's).
"""
