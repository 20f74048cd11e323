"""Geometry of a rigid chain of touching spheres between two parallel walls.

Frame and units follow ``docs/contract.md`` (the paper's Fig. 1):

* x is the wall normal (velocity-gradient direction), y the flow direction and
  z the vorticity axis. The walls sit at x = 0 and x = h.
* Lengths are in sphere diameters d; ``h = math.inf`` removes the upper wall.
* The chain has n equal touching spheres; its centre of symmetry is at
  (x, 0, 0) (the lateral position y, z never matters) and its unit
  orientation is p. Sphere k = 1..n sits at (x, 0, 0) + (k - (n + 1)/2) p.
* The gap of a sphere to a wall, in units of d, is
  eps = (centre distance to the wall) - 1/2.

All functions here are pure: numbers and arrays in, new arrays out.
"""
import math
import numbers

import numpy as np
from numpy.typing import ArrayLike

S_INF = 5.0 * math.pi / 12.0
"""Stresslet S_xy of a free sphere in unbounded shear (paper Eq. 10), in units
of eta * gammadot * d**3 (``(20/3) pi a**3 * (1/2)`` with a = d/2)."""

MAX_SPHERES = 64
"""Largest chain length accepted by :func:`validate_chain`."""

P_TOL = 1e-6
"""Default tolerance on | |p| - 1 | for an orientation vector."""

H_MAX = 1e8
"""Largest finite wall separation accepted (d).  Beyond it the walls are too far to matter
(the slit Green's functions agree with free space to ~1e-9 at h = 1e8) and their
floating-point evaluation loses precision (wrong answers from ~1e12, division by zero from
~1e16): a finite h > H_MAX is refused with a ValueError naming h; ``h = math.inf`` is the
free-space answer (docs/contract.md, section 6)."""


# --------------------------------------------------------------------------
# argument checks (shared by the public functions and the layers above)
# --------------------------------------------------------------------------
def is_real(value):
    """Whether ``value`` is a real scalar number (bool excluded)."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def check_n(n):
    """Return ``n`` as int or raise ValueError naming ``n``."""
    if not isinstance(n, numbers.Integral) or isinstance(n, (bool, np.bool_)):
        raise ValueError(
            f"n must be an integer number of spheres (1 to {MAX_SPHERES}), "
            f"got {n!r} ({type(n).__name__})"
        )
    n = int(n)
    if not 1 <= n <= MAX_SPHERES:
        raise ValueError(f"n must be an integer number of spheres (1 to {MAX_SPHERES}), got {n}")
    return n


def check_h(h):
    """Return ``h`` as float or raise ValueError naming ``h``."""
    if not is_real(h):
        raise ValueError(
            f"h must be a number (wall separation in sphere diameters, inf for no upper "
            f"wall), got {h!r} ({type(h).__name__})"
        )
    try:
        h = float(h)
    except OverflowError:   # an int too large for a float
        raise ValueError(f"h must be > 1 and <= {H_MAX:g}, or inf (no walls), got an integer "
                         f"too large for a float ({len(str(h))} digits)") from None
    if math.isnan(h) or h <= 1.0:
        raise ValueError(f"h must be > 1 (wall separation in sphere diameters), got {h!r}")
    if H_MAX < h < math.inf:
        raise ValueError(f"h must be <= {H_MAX:g} when finite (walls farther than that are free "
                         f"space: give h = inf), got {h!r}")
    return h


def _float(value):
    """``float(value)`` of a real number; inf for an integer too large for a float."""
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _short(value, limit=60):
    """repr of an argument for an error message, at most ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _check_x(x):
    """Return ``x`` as float or raise ValueError naming ``x``."""
    if not is_real(x) or not math.isfinite(_float(x)):
        raise ValueError(
            f"x must be a finite number (height of the chain centre above the lower wall, "
            f"in sphere diameters), got {_short(x)}"
        )
    return float(x)


def _check_tol(p_tol):
    """Return ``p_tol`` as float or raise ValueError naming ``p_tol``."""
    if not is_real(p_tol) or not (0.0 <= float(p_tol) < 1.0):
        raise ValueError(f"p_tol must be a number in [0, 1), got {p_tol!r}")
    return float(p_tol)


def _check_p(p, p_tol=P_TOL):
    """Return ``(p, |p|)`` with p a float array (3,), or raise ValueError naming ``p``."""
    p_tol = _check_tol(p_tol)
    try:
        arr = np.array(p, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"p must be a 3-vector of finite numbers (unit orientation), got "
                         f"{_short(p)}") from None
    if arr.shape != (3,):
        raise ValueError(f"p must have shape (3,) (unit orientation), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"p must be finite, got {arr.tolist()}")
    with np.errstate(over="ignore"):     # |p| ~ 1e308 overflows to inf: refused below
        norm = float(np.linalg.norm(arr))
    if abs(norm - 1.0) > p_tol:
        raise ValueError(
            f"p must be a unit vector (| |p| - 1 | <= {p_tol:g}), got |p| = {norm!r}"
        )
    return arr, norm


def _check_angle(value, name):
    """Return an angle (radians) as float or raise ValueError naming it."""
    if not is_real(value) or not math.isfinite(_float(value)):
        raise ValueError(f"{name} must be a finite number (radians), got {_short(value)}")
    return float(value)


# --------------------------------------------------------------------------
# orientation
# --------------------------------------------------------------------------
def orientation(theta: float, phi: float) -> np.ndarray:
    """Unit orientation vector from the paper's spherical angles.

    Parameters
    ----------
    theta : float
        Polar angle from the vorticity axis z, radians.
    phi : float
        Azimuth in the x-y (gradient-flow) plane measured from the wall normal
        x towards the flow direction y, radians.

    Returns
    -------
    ndarray, shape (3,)
        ``p = (sin(theta) cos(phi), sin(theta) sin(phi), cos(theta))``,
        dimensionless, |p| = 1.

    Raises
    ------
    ValueError
        If ``theta`` or ``phi`` is not a finite real number.
    """
    theta = _check_angle(theta, "theta")
    phi = _check_angle(phi, "phi")
    s = math.sin(theta)
    return np.array([s * math.cos(phi), s * math.sin(phi), math.cos(theta)])


def angles(p: ArrayLike, *, p_tol: float = P_TOL) -> tuple[float, float]:
    """Spherical angles of a unit orientation vector (inverse of :func:`orientation`).

    Parameters
    ----------
    p : array_like, shape (3,)
        Orientation, dimensionless; must satisfy | |p| - 1 | <= ``p_tol``.
    p_tol : float, optional
        Tolerance on the length of ``p``.

    Returns
    -------
    theta : float
        Angle from the vorticity axis z, radians, in [0, pi].
    phi : float
        ``atan2(p_y, p_x)``, radians, in (-pi, pi]. It is 0 when p lies exactly
        on the z axis (the poles), where phi is undefined.

    Raises
    ------
    ValueError
        If ``p`` has the wrong shape, is not finite, or is not of unit length.
    """
    arr, _ = _check_p(p, p_tol)
    rho = math.hypot(arr[0], arr[1])
    theta = math.atan2(rho, arr[2])  # accurate near the poles, in [0, pi]
    if rho == 0.0:
        return theta, 0.0
    phi = math.atan2(arr[1], arr[0])
    if phi == -math.pi:  # atan2(-0.0, negative) gives -pi; keep (-pi, pi]
        phi = math.pi
    return theta, phi + 0.0  # + 0.0 turns -0.0 into 0.0


# --------------------------------------------------------------------------
# sphere positions and gaps
# --------------------------------------------------------------------------
def sphere_offsets(n):
    """Signed positions of the spheres along the chain axis.

    Parameters
    ----------
    n : int
        Number of spheres, 1 to ``MAX_SPHERES``.

    Returns
    -------
    ndarray, shape (n,)
        ``s_k = k - (n + 1)/2`` for k = 1..n, in sphere diameters d: spacing 1,
        symmetric about 0.
    """
    n = check_n(n)
    return np.arange(1, n + 1, dtype=float) - 0.5 * (n + 1)


def sphere_centres(n, x, p):
    """Centres of the spheres of a chain.

    Parameters
    ----------
    n : int
        Number of spheres.
    x : float
        Height of the chain's centre of symmetry above the lower wall, in d.
    p : array_like, shape (3,)
        Unit orientation of the chain axis.

    Returns
    -------
    ndarray, shape (n, 3)
        ``r_k = (x, 0, 0) + s_k p`` in d, with ``s_k`` from :func:`sphere_offsets`.
    """
    x = _check_x(x)
    arr, _ = _check_p(p)
    centres = sphere_offsets(n)[:, None] * arr[None, :]
    centres[:, 0] += x
    return centres


def sphere_gaps(n, h, x, p):
    """Gaps between each sphere and each wall.

    Parameters
    ----------
    n : int
        Number of spheres.
    h : float
        Wall separation in d (> 1); ``math.inf`` removes the upper wall.
    x : float
        Height of the chain centre above the lower wall (x = 0), in d.
    p : array_like, shape (3,)
        Unit orientation of the chain axis.

    Returns
    -------
    lower : ndarray, shape (n,)
        ``eps = r_kx - 1/2``: gap of sphere k to the wall x = 0, in d.
    upper : ndarray, shape (n,)
        ``eps = h - r_kx - 1/2``: gap to the wall x = h, in d (inf when h is inf).
        Negative gaps mean overlap; they are returned, not rejected.
    """
    h = check_h(h)
    heights = sphere_centres(n, x, p)[:, 0]
    lower = heights - 0.5
    upper = np.full_like(heights, math.inf) if math.isinf(h) else h - heights - 0.5
    return lower, upper


def chain_gap(n, h, x, p):
    """Smallest sphere-wall gap of a chain, in d.

    Parameters
    ----------
    n, h, x, p
        As in :func:`sphere_gaps`.

    Returns
    -------
    float
        Minimum of :func:`sphere_gaps` over spheres and both walls (the upper
        wall is ignored when h is inf). Negative means the chain overlaps a wall.
    """
    lower, upper = sphere_gaps(n, h, x, p)
    return float(min(lower.min(), upper.min()))


# --------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------
def validate_chain(n, h, x, p, *, p_tol=P_TOL):
    """Check a chain configuration and return it in canonical types.

    Parameters
    ----------
    n : int
        Number of spheres, an integer 1 to ``MAX_SPHERES`` (bool rejected).
    h : float
        Wall separation in d, > 1, or ``math.inf`` for no walls at all (free
        space: x is then only required to be finite).
    x : float
        Finite height of the chain centre above the lower wall, in d.
    p : array_like, shape (3,)
        Orientation with | |p| - 1 | <= ``p_tol``.
    p_tol : float, optional
        Tolerance on the length of ``p``.

    Returns
    -------
    n : int
    h : float
    x : float
    p : ndarray, shape (3,)
        A new array, renormalised to unit length.

    Raises
    ------
    ValueError
        With a message naming the bad argument: for a bad ``n``, ``h``, ``x`` or
        ``p``, for a chain too long to fit between the walls at any height, and
        for a sphere that overlaps or touches a wall (every gap must be > 0).
    """
    n = check_n(n)
    h = check_h(h)
    x = _check_x(x)
    arr, norm = _check_p(p, p_tol)
    arr = arr / norm
    extent = (n - 1) * abs(arr[0]) + 1.0
    if extent >= h:
        raise ValueError(
            f"chain does not fit between the walls: with n = {n} and p_x = {arr[0]:.6g} it "
            f"spans (n - 1)|p_x| + 1 = {extent:.6g} along x, so h must be > {extent:.6g} "
            f"(got h = {h!r})"
        )
    if math.isinf(h):
        return n, h, x, arr  # no walls (docs/contract.md): every height is allowed
    lower, upper = sphere_gaps(n, h, x, arr)
    for wall, gaps in (("lower wall (x = 0)", lower), (f"upper wall (x = h = {h:g})", upper)):
        k = int(np.argmin(gaps))
        if gaps[k] <= 0.0:
            raise ValueError(
                f"chain at x = {x!r} with p = {np.round(arr, 6).tolist()} overlaps the {wall}: "
                f"sphere {k + 1} of {n} has gap {float(gaps[k]):.6g} (sphere diameters); "
                f"the gap must be > 0"
            )
    return n, h, x, arr


def validate_model_name(name, registry_names):
    """Check that a model name is registered.

    Parameters
    ----------
    name : str
        Requested model name.
    registry_names : iterable of str
        Names of the models that exist.

    Returns
    -------
    str
        ``name`` unchanged.

    Raises
    ------
    ValueError
        ``"unknown model 'x'; available: a, b"`` when ``name`` is not registered.
    """
    names = sorted(registry_names)
    if not isinstance(name, str) or name not in names:
        raise ValueError(f"unknown model {name!r}; available: {', '.join(names) or '(none)'}")
    return name
