"""The direct engine behind the same ``response(x, p)`` interface as a table."""
import numpy as np
from numpy.typing import ArrayLike

from chainslit.chain import geometry
from chainslit.chain.registry import chain_response, get_model


class Direct:
    """Direct evaluation of one model for fixed (n, h): a "source" for the integrator.

    Parameters
    ----------
    n : int, spheres in the chain; h : float, wall separation (d, math.inf: none).
    model : str, registry name; **options : model options (see chain_response).
    """

    def __init__(self, n: int, h: float, model: str = "slit-fts", **options) -> None:
        get_model(model)
        self.n, self.h = geometry._check_n(n), geometry._check_h(h)
        self.model = model
        self.options = dict(options)
        self.meta = {"source": "direct", "model": model, "options": self.options,
                     "n": self.n, "h": self.h}

    def response(self, x: ArrayLike, p: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised response: x (m,), p (m, 3) -> U (m, 3), Omega (m, 3), S (m, 3, 3).

        A scalar x with p of shape (3,) returns single arrays of shape (3,), (3,), (3, 3).
        """
        x = np.asarray(x, dtype=float)
        p = np.asarray(p, dtype=float)
        scalar = x.ndim == 0
        xs = np.atleast_1d(x)
        ps = p.reshape(-1, 3)
        if len(xs) != len(ps):
            raise ValueError(f"x and p must have the same length, got {len(xs)} and {len(ps)}")
        u = np.empty((len(xs), 3))
        om = np.empty((len(xs), 3))
        s = np.empty((len(xs), 3, 3))
        for i, (xi, pi) in enumerate(zip(xs, ps)):
            r = chain_response(self.n, self.h, xi, pi, self.model, **self.options)
            u[i], om[i], s[i] = r.U, r.Omega, r.S
        if scalar:
            return u[0], om[0], s[0]
        return u, om, s

    def __repr__(self):
        return f"Direct(n={self.n}, h={self.h}, model={self.model!r}, options={self.options})"
