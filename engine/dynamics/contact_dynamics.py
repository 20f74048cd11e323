"""Chains with wall contact forces: U = U_flow + M F_c, S = S_flow + S_F F_c (docs/contacts.md).

A coefficient source (a Table, or anything with ``response(x, p)``) gives the motion and
stresslet of the force- and torque-free chain in the flow; the chain's mobility table
(chainslit.tables.mobility_tables) gives its 6 x 6 mobility M (lab frame, generalized force
(F, T about the centre) to (U, Omega)) and its stresslet per unit generalized force S_F
(3, 3, 6). A contact model (chainslit.contacts) adds the walls' forces F_c:

* smooth models (:class:`chainslit.contacts.Repulsion`): F_c from the current gaps;
* the hard core (:class:`chainslit.contacts.HardCore`): the forces that keep every gap at
  or above delta, found each time the motion is evaluated from the unconstrained motion by
  the complementarity problem of :func:`chainslit.contacts.hardcore_multipliers`. The
  motion is thus projected on the admissible set (a gap at delta does not close further)
  wherever the flow would close it; the orbit integrator's step control locates where the
  contact starts and ends (the right-hand side switches there). Why a projection and not an
  event-located switch: the active set (no contact, one end, both ends: jammed) is decided
  from the state alone, so each evaluation is self-contained and the same code serves the
  adaptive orbits and, later, the ensembles.

``external`` adds a constant generalized force (e.g. buoyancy-corrected gravity on the
chain, e_x component negative towards the lower wall). Units: as chainslit.contacts
(forces in eta gammadot d^2, torques in eta gammadot d^3), motion in gammadot d and gammadot,
stresslets in eta gammadot d^3.
"""
import math
from dataclasses import dataclass

import numpy as np

from chainslit import contacts as ct
from chainslit.dynamics import contact_kernel as ck
from chainslit.tables.mobility_tables import mobility_for, spline_fields


@dataclass(frozen=True)
class ContactKernel:
    """The compiled kernel of a :class:`ContactSource` (the stepper's point interface)."""

    coef: np.ndarray
    geom: np.ndarray
    point: object = ck.contact_point
    out_size: int = ck.OUT_SIZE


class ContactSource:
    """``source`` with the walls' contact forces of ``contact`` (and a constant ``external``
    generalized force (6,)): a source for :func:`chainslit.replay` and
    :func:`chainslit.startup`.  Over a Table it has a compiled ``kernel``
    (chainslit.dynamics.contact_kernel: the compiled stepper, ensembles); over another
    source (Direct, FreeChain) :meth:`response` runs in the interpreted stepper.

    Attributes: n, h, contact, mobility, external, meta (the source's, with "contact"),
    kernel (or None).
    """

    def __init__(self, source, contact, mobility=None, external=None):
        self.source = source
        self.contact = ct.check_contact(contact)
        self.n, self.h = int(source.n), float(source.h)
        if not math.isfinite(self.h):
            raise ValueError("contact: a contact model needs walls (h finite)")
        self.mobility = mobility_for(source, mobility)
        ext = np.zeros(6) if external is None else np.asarray(external, dtype=float)
        if ext.shape != (6,) or not np.all(np.isfinite(ext)):
            raise ValueError(f"external must be a finite generalized force (6,), got "
                             f"{external!r}")
        self.external = ext
        self.meta = dict(getattr(source, "meta", {}), contact=self.contact.describe())
        self.flow = getattr(source, "flow", None)
        self._coef, self._geom = self.mobility.full_coef, self.mobility.geom
        self.kernel = self._compiled_kernel()

    def _compiled_kernel(self):
        """The compiled kernel (chainslit.dynamics.contact_kernel) over a table source's
        kernel, or None for another source (then the stepper calls :meth:`response`)."""
        from chainslit.tables.kernel import table_point

        kern = getattr(self.source, "kernel", None)
        if kern is None or getattr(kern, "point", None) is not table_point:
            return None
        c = self.contact
        kind, a, b = ((ck.KIND_HARDCORE, c.delta, 0.0) if isinstance(c, ct.HardCore) else
                      (ck.KIND_REPULSION, c.strength, c.debye_length)
                      if isinstance(c, ct.Repulsion) else (ck.KIND_NONE, 0.0, 0.0))
        geom = ck.pack(kern.geom, self._geom, self._coef, kind, a, b, self.n, self.h,
                       self.external)
        return ContactKernel(coef=np.ascontiguousarray(kern.coef), geom=geom)

    def with_flow(self, flow):
        """The same contact on ``source.with_flow(flow)``."""
        return ContactSource(self.source.with_flow(flow), self.contact, self.mobility,
                             self.external)

    def fields(self, x, p):
        """(M (6, 6), S_F (3, 3, 6)) of the chain at (x, p) from the mobility table."""
        mob, sf = spline_fields(self.n, self.h, self._coef, self._geom, np.array([float(x)]),
                                np.asarray(p, dtype=float).reshape(1, 3))
        return mob[0], sf[0]

    def contact_force(self, x, p, v_free=None, mob=None, magnitude=False):
        """The walls' generalized force F_c (6,) on the chain at (x, p); for the hard core
        it needs the chain's motion without it, v_free (6,), and its mobility.  With
        ``magnitude``, also the sum of the magnitudes of the forces on the spheres
        (eta gammadot d^2; a jammed chain's two end forces do not cancel in it)."""
        p = np.asarray(p, dtype=float)
        force = self.contact.force(self.n, self.h, float(x), p)
        size = 0.0
        if self.contact.smooth and self.contact.active:
            size = float(np.abs(self.contact.sphere_forces(self.n, self.h, float(x), p)).sum())
        elif not self.contact.smooth:
            cons = self.contact.candidates(self.n, self.h, float(x), p)
            if cons:
                lam = ct.hardcore_multipliers(mob, v_free + mob @ force, cons)
                for (g, _), val in zip(cons, lam, strict=True):
                    force = force + g * val
                size = float(lam.sum())
        return (force, size) if magnitude else force

    def response(self, x, p):
        """U (3,), Omega (3,), S (3, 3) of the chain at (x, p) with the contact forces."""
        p = np.asarray(p, dtype=float)
        u, om, s = self.source.response(float(x), p)
        if not self.contact.active and not self.external.any():
            return u, om, s
        mob, sf = self.fields(x, p)
        v_free = np.concatenate([u, om]) + mob @ self.external
        force = self.contact_force(x, p, v_free, mob) if self.contact.active else np.zeros(6)
        total = force + self.external
        v = np.concatenate([u, om]) + mob @ total
        return v[:3], v[3:], np.asarray(s) + sf @ total

    def __repr__(self):
        return f"ContactSource({self.source!r}, {self.contact!r})"


def with_contact(source, contact, mobility=None):
    """``source`` with ``contact`` (a :class:`ContactSource`), or the source itself when the
    contact is None or :class:`chainslit.contacts.NoContact`."""
    contact = ct.check_contact(contact)
    if not contact.active:
        return source
    return ContactSource(source, contact, mobility)


def contact_forces(orbit, source):
    """(magnitudes (m,), smallest gaps (m,)) at the orbit's samples: the sum over spheres of
    the contact force magnitudes (eta gammadot d^2) and the smallest sphere–wall gap (d) of
    an orbit replayed with ``source`` (a :class:`ContactSource`)."""
    mags = np.empty(len(orbit.t))
    gaps = np.empty(len(orbit.t))
    for i, (x, p) in enumerate(zip(orbit.r[:, 0], orbit.p, strict=True)):
        u, om, _ = source.source.response(float(x), p)
        mob, _ = source.fields(x, p)
        v_free = np.concatenate([u, om]) + mob @ source.external
        mags[i] = source.contact_force(x, p, v_free, mob, magnitude=True)[1]
        lo, up = ct.wall_gaps(source.n, source.h, float(x), p)
        gaps[i] = min(lo.min(), up.min())
    return mags, gaps


def contact_statistics(orbit, source):
    """Contact data of an orbit replayed with ``source`` (a :class:`ContactSource`).

    Returns {"time_in_contact": time (1/gammadot) with a non-zero contact force,
    "fraction": its share of the orbit's duration, "max_force" and "mean_force": the largest
    and time-mean magnitude of the contact force (eta gammadot d^2), "min_gap": the smallest
    sphere–wall gap along the samples (d)}; samples are the orbit's accepted steps.
    """
    t = np.asarray(orbit.t)
    mags, gaps = contact_forces(orbit, source)
    return summarise(t, mags, gaps)


def summarise(t, mags, gaps):
    """:func:`contact_statistics` from the samples' times, force magnitudes and gaps."""
    t = np.asarray(t)
    on = (mags > 1e-12 * max(mags.max(), 1.0)).astype(float)
    dt = np.diff(t)
    span = float(t[-1] - t[0]) if len(t) > 1 else 0.0
    in_contact = float(np.sum(0.5 * (on[1:] + on[:-1]) * dt))
    mean = float(np.sum(0.5 * (mags[1:] + mags[:-1]) * dt) / span) if span > 0 else 0.0
    return {"time_in_contact": in_contact, "fraction": in_contact / span if span else 0.0,
            "max_force": float(mags.max()), "mean_force": mean, "min_gap": float(gaps.min())}
