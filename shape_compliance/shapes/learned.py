"""A linear shape basis learned from recorded joint angles (beyond the paper, Section VII).

Principal components of a (T x N) recording of joint angles give k shape basis vectors; the
recording's mean is the basis offset:

    theta = mean + sum_i sigma_i c_i,    J = C^T (constant),

with sigma the component weights (scores). The nominal sigma_0 is a truncated Fourier series
in the carrier phase fitted to the recorded scores when the recording's phases are known (a
gait is periodic in the phase, so its scores are too), or a constant (zero: the mean shape)
otherwise. Stored as a .npz with `components` (k x N), `mean` (N,) and optionally
`nominal_scores`, either (k,) constants or (k, 2H + 1) Fourier coefficients ordered
[a_0, a_1, b_1, ..., a_H, b_H] for a_0 + sum_h a_h cos(h phase) + b_h sin(h phase).
"""

from typing import Optional

import numpy as np

from shape_compliance.gait import GaitParameters
from shape_compliance.shapes.base import FixedBasisShapeFunction


class LearnedBasis(FixedBasisShapeFunction):
    """Linear shape function from principal components; sigma = component weights."""

    family = 'learned'

    def __init__(self, components: np.ndarray, mean: np.ndarray,
                 nominal_scores: Optional[np.ndarray] = None) -> None:
        """Create the shape function.

        :param components: (k, N) basis vectors, one row per shape parameter.
        :param mean: (N,) offset.
        :param nominal_scores: (k,) or (k, 2H + 1) Fourier coefficients of sigma_0(phase).
        :raises ValueError: for inconsistent shapes or non-finite values.
        """
        comps = np.atleast_2d(np.asarray(components, dtype=float))
        mean = np.asarray(mean, dtype=float).ravel()
        k, n = comps.shape
        if mean.shape != (n,):
            raise ValueError(f'mean must have {n} entries (one per joint)')
        coef = np.zeros((k, 1)) if nominal_scores is None else \
            np.asarray(nominal_scores, dtype=float)
        if coef.ndim == 1:
            coef = coef[:, None]
        if coef.shape[0] != k or coef.shape[1] % 2 != 1:
            raise ValueError('nominal_scores must be (k,) or (k, 2H + 1)')
        for name, a in (('components', comps), ('mean', mean), ('nominal_scores', coef)):
            if not np.all(np.isfinite(a)):
                raise ValueError(f'{name} must be finite')
        self.components = comps
        self.mean = mean
        self.coefficients = coef
        self.n_joints = n
        self.names = tuple(f'c{i + 1}' for i in range(k))
        self._set_basis(np.ascontiguousarray(comps.T), self.mean)
        self._harmonics = np.arange(1, (coef.shape[1] - 1) // 2 + 1)

    def nominal(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """sigma_0(phase) from the Fourier coefficients."""
        c = self.coefficients
        hp = self._harmonics * phase
        return c[:, 0] + c[:, 1::2] @ np.cos(hp) + c[:, 2::2] @ np.sin(hp)

    def nominal_phase_derivative(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """d sigma_0 / d phase, analytic."""
        c, h = self.coefficients, self._harmonics
        hp = h * phase
        return c[:, 2::2] @ (h * np.cos(hp)) - c[:, 1::2] @ (h * np.sin(hp))

    def save(self, path: str) -> None:
        """Write the basis as the .npz that `learned_basis_file` names."""
        np.savez(path, components=self.components, mean=self.mean,
                 nominal_scores=self.coefficients)


def fit_learned_basis(angles: np.ndarray, n_components: int,
                      phases: Optional[np.ndarray] = None, harmonics: int = 2) -> LearnedBasis:
    """Learn a linear shape basis from recorded joint angles by PCA (SVD).

    :param angles: (T, N) joint angles of the driven joints [rad].
    :param n_components: k, the number of shape parameters.
    :param phases: (T,) carrier phase of each sample; when given, sigma_0(phase) is a least
        squares Fourier fit of the scores with `harmonics` harmonics, else zero (the mean).
    :param harmonics: H of the Fourier fit.
    :return: the learned shape function.
    :raises ValueError: for too few samples or components.
    """
    x = np.asarray(angles, dtype=float)
    if x.ndim != 2 or x.shape[0] < 2:
        raise ValueError('angles must be (T, N) with T >= 2')
    if not 1 <= n_components <= min(x.shape):
        raise ValueError(f'n_components must be in [1, {min(x.shape)}]')
    mean = x.mean(axis=0)
    centred = x - mean
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    comps = vt[:n_components]
    # Fix each component's sign (SVD leaves it free) so that refits are reproducible.
    signs = np.sign(comps[np.arange(n_components), np.argmax(np.abs(comps), axis=1)])
    comps = comps * signs[:, None]
    coef = None
    if phases is not None:
        ph = np.asarray(phases, dtype=float).ravel()
        if ph.shape != (x.shape[0],):
            raise ValueError('phases must have one entry per sample')
        scores = centred @ comps.T
        cols = [np.ones_like(ph)]
        for h in range(1, harmonics + 1):
            cols += [np.cos(h * ph), np.sin(h * ph)]
        design = np.stack(cols, axis=1)
        coef = np.linalg.lstsq(design, scores, rcond=None)[0].T
    return LearnedBasis(comps, mean, coef)


def load_learned_basis(path: str) -> LearnedBasis:
    """Read a basis written by :meth:`LearnedBasis.save` (or any .npz with the same keys).

    :param path: .npz file with `components`, `mean` and optionally `nominal_scores`.
    :return: the shape function.
    :raises ValueError: if a key is missing or the arrays are inconsistent.
    """
    with np.load(path) as data:
        for key in ('components', 'mean'):
            if key not in data:
                raise ValueError(f'{path} has no {key!r} array')
        scores = data['nominal_scores'] if 'nominal_scores' in data else None
        return LearnedBasis(data['components'], data['mean'], scores)
