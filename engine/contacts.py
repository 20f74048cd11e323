"""Near-contact forces between a chain's spheres and the walls, as data (docs/contacts.md).

Hydrodynamics alone lets the gap between a chain end and a wall fall without bound (to
1e-10 d and below over a period; the paper's Fig. 12); a real particle or wall has roughness
or a surface charge. A contact model adds wall-normal forces on the spheres:

* :class:`NoContact` (the default everywhere): hydrodynamics only, the paper's problem;
* :class:`HardCore` ``(delta)``: no sphere–wall gap below ``delta`` (d), the roughness model
  of da Cunha & Hinch (J. Fluid Mech. 309, 1996) with a wall in place of the second particle.
  The contact force only pushes and does no more than keep the gap at delta: a constraint,
  whose force is found with the chain's motion (:func:`hardcore_multipliers`);
* :class:`Repulsion` ``(strength, debye_length)``: a screened-electrostatic (exponential)
  repulsion F = strength exp(-gap / debye_length) on each sphere from each wall.

Sphere k of a chain of n spheres with centre height x and unit orientation p sits at height
x + s_k p_x, s_k = k - (n - 1)/2 (d), so its gaps are g_k = x + s_k p_x - 1/2 to the lower
wall and h - x - s_k p_x - 1/2 to the upper. A wall-normal force f on sphere k (e_x from
the lower wall, -e_x from the upper) acts on the rigid chain as the generalized force
G (f) with G = (n_w, s_k p x n_w) (force, torque about the centre), n_w the wall's normal
into the fluid. The same G maps the chain's motion (U, Omega) to the rate of that gap,
dg/dt = G . (U, Omega).

Units: lengths in d; forces in eta gammadot d^2 and torques in eta gammadot d^3, with the
flow's scale as gammadot (chainslit.flows), the units of the mobility tables' generalized
forces. This module uses numpy only (the bottom layer, beside the flows).
"""
import math
from dataclasses import dataclass

import numpy as np

FORCE_UNIT = "eta gammadot d^2"
ACTIVE_SLACK = 1e-9
"""A hard-core constraint is a candidate when its gap is below delta (1 + ACTIVE_SLACK)."""


def _positive(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return float(value)


def offsets(n):
    """s_k (n,): the sphere centres' offsets along p from the chain centre (d)."""
    return np.arange(n, dtype=float) - 0.5 * (n - 1)


def wall_gaps(n, h, x, p):
    """(lower (n,), upper (n,)) gaps of every sphere to the walls (d)."""
    xk = x + offsets(n) * p[0]
    return xk - 0.5, h - xk - 0.5


def generalized(n, p, k, upper):
    """G (6,): the generalized force (force, torque about the centre) on the chain of a unit
    wall-normal force on sphere k from the lower wall (upper False) or the upper wall; also
    the map from (U, Omega) to the rate of that sphere's gap."""
    normal = np.array([-1.0 if upper else 1.0, 0.0, 0.0])
    arm = offsets(n)[k] * np.asarray(p, dtype=float)
    return np.concatenate([normal, np.cross(arm, normal)])


class Contact:
    """A contact model (subclasses): :meth:`force` (smooth forces) and :meth:`candidates`
    (hard constraints), :meth:`describe`."""

    smooth = True
    """Whether the model is a smooth force (else constraints, :meth:`candidates`)."""

    def force(self, n, h, x, p):
        """The generalized force (6,) of the model's smooth forces on the chain."""
        return np.zeros(6)

    def candidates(self, n, h, x, p):
        """[(G (6,), gap)] of the constraints that may act now (hard models); [] otherwise."""
        return []

    def describe(self):
        return {"contact": type(self).__name__}

    @property
    def active(self):
        """False for :class:`NoContact` (the contact-free code paths run unchanged)."""
        return True


@dataclass(frozen=True)
class NoContact(Contact):
    """Hydrodynamics only (the paper's problem; the default)."""

    @property
    def active(self):
        return False


@dataclass(frozen=True)
class HardCore(Contact):
    """No sphere–wall gap below ``delta`` (d): a unilateral constraint, its force normal to
    the wall, pushing only, non-zero only while the gap is at delta and the flow closes it."""

    delta: float

    smooth = False

    def __post_init__(self):
        object.__setattr__(self, "delta", _positive(self.delta, "delta"))
        if self.delta >= 0.5:
            raise ValueError(f"delta must be < 0.5 d (a roughness, not a spacer), got "
                             f"{self.delta!r}")

    def candidates(self, n, h, x, p):
        """The end spheres' constraints whose gaps are within the slack of delta: the lowest
        sphere against the lower wall, the highest against the upper (at most two)."""
        lo, up = wall_gaps(n, h, x, p)
        limit = self.delta * (1.0 + ACTIVE_SLACK)
        out = []
        for gaps, upper in ((lo, False), (up, True)):
            k = int(np.argmin(gaps))
            if gaps[k] <= limit:
                out.append((generalized(n, p, k, upper), float(gaps[k])))
        return out

    def describe(self):
        return {"contact": "HardCore", "delta": self.delta, "units": "d"}


@dataclass(frozen=True)
class Repulsion(Contact):
    """Screened-electrostatic repulsion: a force ``strength`` exp(-gap / ``debye_length``)
    on every sphere from each wall, along the wall's normal into the fluid.

    strength : force at contact (eta gammadot d^2; with Brownian motion kT / d per unit
    strength is the natural scale); debye_length : decay length (d).
    """

    strength: float
    debye_length: float

    def __post_init__(self):
        object.__setattr__(self, "strength", _positive(self.strength, "strength"))
        object.__setattr__(self, "debye_length", _positive(self.debye_length, "debye_length"))

    def sphere_forces(self, n, h, x, p):
        """(n,) the net wall-normal force on each sphere (e_x component)."""
        lo, up = wall_gaps(n, h, x, p)
        return self.strength * (np.exp(-lo / self.debye_length) - np.exp(-up / self.debye_length))

    def force(self, n, h, x, p):
        p = np.asarray(p, dtype=float)
        f = self.sphere_forces(n, h, x, p)
        arm = offsets(n)
        torque = np.cross(p, np.array([1.0, 0.0, 0.0])) * float(np.dot(arm, f))
        return np.concatenate([[f.sum(), 0.0, 0.0], torque])

    def rest_gap(self, force):
        """The gap (d) at which a sphere pushed against the lower wall by a wall-normal force
        ``force`` (> 0, towards the wall) is held at rest, far from the upper wall: the
        repulsion balances it, strength exp(-gap / debye_length) = force."""
        force = _positive(force, "force")
        return self.debye_length * math.log(self.strength / force)

    def describe(self):
        return {"contact": "Repulsion", "strength": self.strength,
                "debye_length": self.debye_length, "units": {"strength": FORCE_UNIT,
                                                            "debye_length": "d"}}


NONE = NoContact()


def check_contact(contact):
    """``contact`` as a :class:`Contact` (None: :data:`NONE`); ValueError naming it otherwise."""
    if contact is None:
        return NONE
    if not isinstance(contact, Contact):
        raise ValueError(f"contact must be a chainslit.contacts model (NoContact, HardCore, "
                         f"Repulsion) or None, got {contact!r}")
    return contact


def parse(text):
    """A contact model from the CLI's ``none``, ``hardcore:delta=1e-3`` or
    ``repulsion:strength=10,debye_length=0.01``; ValueError naming ``--contact``."""
    name, _, rest = str(text).partition(":")
    kinds = {"none": NoContact, "hardcore": HardCore, "repulsion": Repulsion}
    if name not in kinds:
        raise ValueError(f"--contact must be none, hardcore:delta=D or repulsion:strength=A,"
                         f"debye_length=L, got {text!r}")
    params = {}
    for item in filter(None, rest.split(",")):
        key, eq, value = item.partition("=")
        try:
            params[key.strip()] = float(value)
        except ValueError:
            eq = ""
        if not eq:
            raise ValueError(f"--contact: {item!r} is not name=number")
    try:
        return kinds[name](**params)
    except TypeError as exc:
        raise ValueError(f"--contact {text!r}: {exc}") from None


def hardcore_multipliers(mob, v_free, constraints):
    """Contact force magnitudes lambda (k,) >= 0 of the active hard-core constraints.

    mob : (6, 6) the chain's mobility; v_free : (6,) its motion (U, Omega) without contact
    forces; constraints : [(G (6,), gap)] from :meth:`HardCore.candidates` (k <= 2).
    The gap rates are r = G^T (v_free + M G lambda); the multipliers solve the linear
    complementarity problem lambda >= 0, r >= 0, lambda_c r_c = 0 (a pushing force only
    where the gap would otherwise close), by trying the active sets smallest first: exact
    for k <= 2, the only case for a rigid chain (its two ends).
    """
    k = len(constraints)
    if k == 0:
        return np.zeros(0)
    g = np.stack([c[0] for c in constraints], axis=1)          # (6, k)
    r0 = g.T @ v_free
    a = g.T @ mob @ g
    subsets = sorted((tuple(i for i in range(k) if mask >> i & 1) for mask in range(1 << k)),
                     key=len)
    for sub in subsets:
        lam = np.zeros(k)
        if sub:
            idx = list(sub)
            try:
                lam[idx] = np.linalg.solve(a[np.ix_(idx, idx)], -r0[idx])
            except np.linalg.LinAlgError:
                continue
        rate = r0 + a @ lam
        if np.all(lam >= 0.0) and np.all(rate >= -1e-12 * (1.0 + np.abs(r0).max())):
            return lam
    raise ValueError("contact: no admissible contact force (the constraints are "
                     "inconsistent: the chain cannot fit between the walls at delta)")
