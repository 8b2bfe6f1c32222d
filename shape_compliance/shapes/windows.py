"""Spatial activation windows, eqs. (13)-(18): planar amplitude windows and torsional windows.

Planar (eqs. 13-14), over the in-plane joints of a snake:

    theta(s) = A(s, t) sin(eta s - phase),   A(s, t) = sum_j A_j exp(-(s - mu_j)^2 / (2 psi^2))

with sigma = (A_1, ..., A_W). Torsional (eqs. 17-18), over all joints of a snake whose joint
axes alternate: the odd joints (1-based; 0-based even indices) take
sum_k A_k cos(phi_k) G_k sin(eta s - phase) and the even joints the same with sin(phi_k);
sigma = (phi_1, ..., phi_W) and the A_k come from the gait.

Static windows (Figs. 5, 6) stay where they are put. Travelling windows (eq. 15) move with the
carrier wave, mu_j = mu_j0 + mod(phase / eta, spacing), recirculate by one spacing and hand
their parameters on to the next window down the body (eq. 16, A_{k+1} <- A_k, A_1 keeping its
value). Recirculating the W body windows alone would make A(s, t) jump: the window leaving at
the tail vanishes and the one entering at the head appears. So the travelling windows are one
slice of a lattice that also holds "ghost" windows beyond the body ends, enough to cover the
body plus `ghost_coverage` widths on either side:

- ghosts ahead of the head carry sigma_1 (they are part of sigma_1's Jacobian column), which
  is exactly the value eq. (16) gives the window entering the body;
- ghosts behind the tail carry the frozen values handed out of the body at earlier
  recirculations (initially the nominal); they are not shape parameters.

A recirculation then only relabels the lattice, and theta is continuous across it up to the
truncated Gaussian tails (exp(-coverage^2 / 2), 1.5e-8 for the default coverage of 6). For
waves travelling toward the head (phase decreasing) the mirrored rule is used (A_k <- A_{k+1},
A_W keeping its value); that direction is continuous only where neighbouring windows agree,
since the head ghosts follow sigma_1.

Normalisation (travelling windows only, on by default): the lattice of unit windows sums to
c = sum_m exp(-(m spacing)^2 / (2 psi^2)) at a window centre, 1.27 for windows one spacing =
2 psi apart; the basis is divided by c so that equal amplitudes A reproduce the serpenoid's
peak amplitude A (the paper's A0 = 1 for every controller of Fig. 10). Static windows have
no lattice beyond the body ends, so one constant cannot do it; with `normalize_static` each
joint's window weights are divided by their sum instead (a partition of unity), and equal
amplitudes A give exactly A at every joint (Fig. 10's CPG with force: nine windows fixed at
the joints).
"""

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from shape_compliance.gait import GaitParameters
from shape_compliance.shapes.base import ShapeFunction

#: Lattice windows are kept while their Gaussian is above exp(-DEFAULT_COVERAGE^2 / 2) on the body.
DEFAULT_COVERAGE = 6.0


def window_layout(layout: str, spatial_frequency: float, count: int,
                  joint_arc_length: np.ndarray) -> Tuple[np.ndarray, float]:
    """Window centres at phase 0 and their spacing for one of the paper's layouts.

    :param layout: 'peaks' (highest curvature of sin(eta s): (pi/2 + k pi) / eta, spacing
        pi / eta), 'peaks_and_zeros' (k pi / (2 eta) from the head, spacing pi / (2 eta)) or
        'joints' (one window at each driven joint, spacing the joint spacing).
    :param spatial_frequency: eta.
    :param count: number of windows (ignored for 'joints').
    :param joint_arc_length: s of the driven joints.
    :return: (centres, spacing).
    :raises ValueError: for an unknown layout or a count < 1.
    """
    eta = float(spatial_frequency)
    if layout == 'joints':
        s = np.asarray(joint_arc_length, dtype=float)
        return s.copy(), float(np.mean(np.diff(s))) if s.size > 1 else 2.0 * math.pi
    if count < 1:
        raise ValueError('at least one window is needed')
    if layout == 'peaks':
        spacing = math.pi / eta
        return 0.5 * spacing + spacing * np.arange(count), spacing
    if layout == 'peaks_and_zeros':
        spacing = 0.5 * math.pi / eta
        return spacing * np.arange(count), spacing
    raise ValueError(f"unknown window layout {layout!r}: 'peaks', 'peaks_and_zeros' or 'joints'")


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


class ActivationWindows(ShapeFunction):
    """Planar amplitude windows, eqs. (13)-(16); linear in sigma = (A_1, ..., A_W).

    The Jacobian moves with the windows and the carrier, so its phase derivatives are
    analytic here (:meth:`jacobian_phase_derivative`, and the second derivative that the
    exact shape-space admittance of a moving basis needs,
    :meth:`jacobian_phase_second_derivative`).
    """

    family = 'windows'
    linear = True
    #: sigma_0 (window amplitudes or twists) does not depend on the phase.
    nominal_depends_on_phase = False
    _prefix = 'A'

    def __init__(self, arc_length: np.ndarray, centers: Sequence[float], width: float,
                 spatial_frequency: float = 1.5, travel: bool = False,
                 spacing: Optional[float] = None, ghosts: bool = True, normalize: bool = True,
                 ghost_coverage: float = DEFAULT_COVERAGE, normalize_static: bool = False
                 ) -> None:
        """Create the windows over joints at arc lengths `arc_length`.

        :param arc_length: s of each driven joint (see :func:`body_arc_length`).
        :param centers: window centres mu_j at phase 0, head first.
        :param width: psi, the windows' standard deviation in s.
        :param spatial_frequency: eta of the carrier sin(eta s - phase).
        :param travel: windows move with the carrier and recirculate (eq. 15).
        :param spacing: distance between window centres for recirculation; default the
            centres' own spacing (which must be uniform when travelling).
        :param ghosts: keep ghost windows beyond the body ends (travelling only), making
            theta continuous across recirculation.
        :param normalize: divide a travelling lattice by its sum at a centre (see module).
        :param ghost_coverage: how many widths beyond the body ends ghosts reach.
        :param normalize_static: static windows: each joint's weights sum to 1 (see module).
        :raises ValueError: for bad widths, spacings or centres, or `normalize_static` on
            travelling windows.
        """
        self.s = np.asarray(arc_length, dtype=float)
        self.n_joints = self.s.size
        centers = np.atleast_1d(np.asarray(centers, dtype=float))
        if centers.size < 1 or not np.all(np.isfinite(centers)):
            raise ValueError('window centres must be one or more finite values')
        if not (math.isfinite(width) and width > 0.0):
            raise ValueError('window width must be > 0')
        self.width = float(width)
        self.n_windows = centers.size
        self.names = tuple(f'{self._prefix}{j + 1}' for j in range(self.n_windows))
        self.travel = bool(travel)
        if spacing is None or spacing == 0.0:
            if centers.size < 2:
                if self.travel:
                    raise ValueError('a single travelling window needs an explicit spacing')
                spacing = 2.0 * math.pi
            else:
                spacing = float(np.mean(np.diff(centers)))
        self.spacing = float(spacing)
        if not (math.isfinite(self.spacing) and self.spacing > 0.0):
            raise ValueError('window spacing must be > 0')
        if self.travel and centers.size > 1 and \
                np.max(np.abs(np.diff(centers) - self.spacing)) > 1e-6 * max(1.0, self.spacing):
            raise ValueError('travelling windows need centres evenly spaced by the spacing')
        self.centers0 = centers
        self.ghosts = bool(ghosts) and self.travel
        if normalize_static and self.travel:
            raise ValueError('normalize_static is for static windows (travelling ones use '
                             'normalize)')
        self.normalize_static = bool(normalize_static)
        self._build_lattice(float(ghost_coverage), bool(normalize) and self.travel)
        self._eta = float(spatial_frequency)
        self._eta_s = self._eta * self.s
        self._gait = GaitParameters(spatial_frequency=self._eta)
        self._nominal_gait = None
        self._nominal = None
        self._zeros_p = _read_only(np.zeros(self.n_windows))
        self.reset()

    # ---------------------------------------------------------------- lattice
    def _build_lattice(self, coverage: float, normalize: bool) -> None:
        w, d, mu1 = self.n_windows, self.spacing, float(self.centers0[0])
        head = tail = 0
        if self.ghosts:
            reach = coverage * self.width
            s_lo, s_hi = float(self.s.min()), float(self.s.max())
            # A head ghost matters if, at the furthest offset (one spacing), it reaches the body.
            while mu1 - (head + 1) * d + d > s_lo - reach:
                head += 1
            while mu1 + (w + tail) * d < s_hi + reach:
                tail += 1
        self.n_head, self.n_tail = head, tail
        if self.travel:
            lattice = mu1 + d * np.arange(-head, w + tail)
        else:
            lattice = self.centers0.copy()
        self.lattice0 = lattice
        k = lattice.size
        root2psi = math.sqrt(2.0) * self.width
        self._a = (self.s[:, None] - lattice[None, :]) / root2psi   # (s - mu) / (sqrt 2 psi)
        # exp(-(a - o)^2) = exp(-a^2 + 2 o a - o^2): one matrix-vector product per tick.
        self._quad = np.stack([-self._a ** 2, self._a, np.ones_like(self._a)],
                              axis=-1).reshape(-1, 3)
        self._quad_weights = np.array([1.0, 0.0, 0.0])
        self._root2psi = root2psi
        norm = 1.0
        if normalize:
            m = np.arange(1, int(coverage * self.width / d) + 3)
            norm = 1.0 + 2.0 * float(np.sum(np.exp(-(m * d) ** 2 / (2.0 * self.width ** 2))))
        self.normalization = norm
        proj = np.zeros((k, w))
        proj[:head, 0] = 1.0                       # head ghosts follow sigma_1
        proj[head:head + w, :] = np.eye(w)
        self._proj = proj
        # [P | frozen] / c: slot columns and the frozen tail term in one product.
        self._pf = np.zeros((k, w + 1))
        self._pf[:, :w] = proj / norm
        if not self.travel:
            self._g_static = self._static_weights(np.exp(-self._a ** 2))

    def _static_weights(self, g: np.ndarray) -> np.ndarray:
        """Static window weights, each row divided by its sum when `normalize_static`."""
        return g / g.sum(axis=1, keepdims=True) if self.normalize_static else g

    def _offset(self, phase: float) -> float:
        """Window displacement along s at `phase` in the current lattice labelling."""
        if not self.travel:
            return 0.0
        if self._phase_ref is None:
            self._sync(phase)
        return self._offset_ref + (phase - self._phase_ref) / self._eta

    def _sync(self, phase: float) -> None:
        """Label the lattice as eq. (15) does at `phase`: offset mod(phase / eta, spacing).

        Done at the first use after a reset, which knows no phase (a controller may be reset
        in the middle of a run).
        """
        self._offset_ref = math.fmod(phase / self._eta, self.spacing) % self.spacing
        self._phase_ref = phase

    def _gaussians(self, phase: float) -> np.ndarray:
        """G (n_joints x lattice size) at `phase`."""
        if not self.travel:
            return self._g_static
        if self._phase_ref is None:
            self._sync(phase)
        o = (self._offset_ref + (phase - self._phase_ref) / self._eta) / self._root2psi
        v = self._quad_weights
        v[1] = 2.0 * o
        v[2] = -o * o
        g = np.exp(self._quad @ v)
        return g.reshape(self._a.shape)

    def _gaussian_derivatives(self, phase: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """G, dG/dphase and d2G/dphase2 (the windows move at 1 / eta per unit phase)."""
        g = self._gaussians(phase)
        if not self.travel:
            zero = np.zeros_like(g)
            return g, zero, zero
        z = self._a - self._offset(phase) / self._root2psi
        rate = 1.0 / self._eta
        dg = g * z * (math.sqrt(2.0) / self.width * rate)
        ddg = g * (2.0 * z * z - 1.0) * (rate * rate / self.width ** 2)
        return g, dg, ddg

    def _carrier(self, phase: float) -> Tuple[np.ndarray, np.ndarray]:
        """sin(eta s - phase) and its phase derivative -cos(eta s - phase)."""
        arg = self._eta_s - phase
        return np.sin(arg), -np.cos(arg)

    def amplitude_envelope(self, sigma: np.ndarray, phase: float,
                           arc_length: Optional[np.ndarray] = None) -> np.ndarray:
        """A(s, t) of eq. (14), ghosts included (Fig. 4).

        :param sigma: window amplitudes.
        :param phase: carrier phase [rad].
        :param arc_length: where to evaluate it (default the driven joints).
        :return: A at each point.
        """
        s = self.s if arc_length is None else np.asarray(arc_length, dtype=float)
        mu = self.lattice0 + self._offset(phase)
        g = np.exp(-(s[:, None] - mu[None, :]) ** 2 / (2.0 * self.width ** 2))
        if not self.travel:
            g = self._static_weights(g)
        pf = self._pf
        return g @ (pf[:, :self.n_windows] @ np.asarray(sigma, dtype=float) + pf[:, -1])

    def centers(self, phase: float) -> np.ndarray:
        """Centres of the W body windows at `phase` in the current labelling [s units]."""
        return self.centers0 + self._offset(phase)

    # ---------------------------------------------------------------- ShapeFunction
    def configure(self, gait: GaitParameters) -> None:
        """Follow the gait's spatial frequency (carrier and window speed 1 / eta)."""
        self._gait = gait
        eta = float(gait.spatial_frequency)
        if eta != self._eta:
            self._eta = eta
            self._eta_s = eta * self.s
            self._version += 1

    def reset(self) -> None:
        """Labelling back to phase 0; tail ghosts back to the nominal of the last window."""
        self._offset_ref = 0.0
        self._phase_ref = None           # labelled at the first phase seen (see _sync)
        self._version = getattr(self, '_version', 0) + 1
        self._cache_phase = None
        self._cache_version = -1
        self._reset_frozen()

    def _reset_frozen(self) -> None:
        last = float(self.nominal(self._gait, 0.0)[-1])
        self._frozen = np.full(self.n_tail, last)
        self._update_frozen_column()

    def _update_frozen_column(self) -> None:
        if self.n_tail:
            self._pf[-self.n_tail:, -1] = self._frozen / self.normalization

    def _hand_out(self, values: np.ndarray) -> None:
        """Forward recirculation: the last body window becomes the first tail ghost."""
        if self.n_tail:
            self._frozen[1:] = self._frozen[:-1].copy()
            self._frozen[0] = values[-1]

    def _take_back(self) -> None:
        """Backward recirculation: the tail ghosts move one place toward the body."""
        if self.n_tail:
            self._frozen[:-1] = self._frozen[1:].copy()

    def advance(self, phase_before: float, phase_after: float,
                sigma_d: np.ndarray) -> Optional[np.ndarray]:
        """Move the windows with the carrier; recirculate and hand parameters on (eq. 16).

        :return: index map (new parameter k carries old parameter map[k]) or None.
        """
        if not self.travel:
            return None
        if self._phase_ref is None:
            self._sync(phase_before)
        self._offset_ref += (phase_after - self._phase_ref) / self._eta
        self._phase_ref = phase_after
        d = self.spacing
        if 0.0 <= self._offset_ref < d:
            return None
        w = self.n_windows
        forward = np.concatenate(([0], np.arange(w - 1))).astype(np.intp)
        backward = np.concatenate((np.arange(1, w), [w - 1])).astype(np.intp)
        remap = np.arange(w, dtype=np.intp)
        current = np.asarray(sigma_d, dtype=float)
        while self._offset_ref >= d:
            self._offset_ref -= d
            self._hand_out(current[remap])
            remap = remap[forward]
        while self._offset_ref < 0.0:
            self._offset_ref += d
            self._take_back()
            remap = remap[backward]
        self._update_frozen_column()
        self._version += 1
        return remap

    def _terms(self, phase: float) -> np.ndarray:
        """carrier * (G @ [P | frozen]) / c, cached for the tick's phase."""
        if phase != self._cache_phase or self._version != self._cache_version:
            carrier = np.sin(self._eta_s - phase)
            jfull = carrier[:, None] * (self._gaussians(phase) @ self._pf)
            w = self.n_windows
            self._jfull, self._j, self._tail = jfull, jfull[:, :w], jfull[:, w]
            self._cache_phase = phase
            self._cache_version = self._version
        return self._jfull

    def evaluate(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """theta = A(s, t) sin(eta s - phase) (eq. 13), ghosts included."""
        self._terms(phase)
        return self._j @ sigma + self._tail

    def jacobian(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """J[i, k] = carrier_i (G_ik + [k = 0] sum of head ghosts) / c; independent of sigma."""
        self._terms(phase)
        return self._j

    def _jacobian_series(self, phase: float, order: int) -> np.ndarray:
        g, dg, ddg = self._gaussian_derivatives(phase)
        car, dcar = self._carrier(phase)
        p = self._pf[:, :self.n_windows]
        base, d1 = g @ p, dg @ p
        if order == 1:
            return dcar[:, None] * base + car[:, None] * d1
        # carrier'' = -carrier
        return -car[:, None] * base + 2.0 * dcar[:, None] * d1 + car[:, None] * (ddg @ p)

    def jacobian_phase_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """dJ/dphase: the carrier's travel plus the windows' motion (travelling only)."""
        return self._jacobian_series(phase, 1)

    def jacobian_phase_second_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """d2J/dphase2 (times omega^2 gives J_dd for eq. 9 with a moving basis)."""
        return self._jacobian_series(phase, 2)

    def nominal(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """sigma_0 = the gait's window amplitudes (all `amplitude` unless given per window).

        The same read-only array is returned while the gait is unchanged.
        """
        if gait is not self._nominal_gait:
            self._nominal = _read_only(gait.window_amplitude_array(self.n_windows).copy())
            self._nominal_gait = gait
        return self._nominal

    def nominal_phase_derivative(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """Zero: window amplitudes do not depend on the phase."""
        return self._zeros_p


class TorsionalWindows(ActivationWindows):
    """Torsional windows, eqs. (17)-(18); nonlinear in sigma = (phi_1, ..., phi_W).

    Each window's amplitude A_k (from the gait) is rotated by phi_k from the plane of the odd
    joints (plane 0) into the plane of the even joints (plane 1). phi = 0 is the planar wave.
    Travelling torsional windows pass twists on like the planar ones pass amplitudes; a tail
    ghost keeps the amplitude and twist it left the body with.
    """

    family = 'torsional_windows'
    linear = False
    _prefix = 'phi'

    def __init__(self, arc_length: np.ndarray, centers: Sequence[float], width: float,
                 spatial_frequency: float = 1.5, travel: bool = False,
                 spacing: Optional[float] = None, ghosts: bool = True, normalize: bool = True,
                 planes: Optional[Sequence[int]] = None,
                 twists: Optional[Sequence[float]] = None,
                 ghost_coverage: float = DEFAULT_COVERAGE) -> None:
        """Create the windows over all joints of the chain.

        :param planes: 0 for a joint in the odd-joint plane (cos phi), 1 for the even-joint
            plane (sin phi); default alternating 0, 1, 0, ... from the head.
        :param twists: nominal phi_k (default zeros: the planar wave).
        The other parameters are those of :class:`ActivationWindows`.
        """
        n = np.asarray(arc_length).size
        planes = np.arange(n) % 2 if planes is None else np.asarray(planes, dtype=int)
        if planes.shape != (n,) or not np.all((planes == 0) | (planes == 1)):
            raise ValueError('planes must give 0 or 1 for every joint')
        self._plane0 = (planes == 0).astype(float)
        self._plane1 = (planes == 1).astype(float)
        w = np.atleast_1d(centers).size
        tw = np.zeros(w) if twists is None or len(twists) == 0 else \
            np.asarray(twists, dtype=float)
        if tw.shape != (w,) or not np.all(np.isfinite(tw)):
            raise ValueError(f'twists needs {w} finite values')
        self._twists = _read_only(tw)
        self._nominal_twists_gait: Optional[GaitParameters] = None
        super().__init__(arc_length, centers, width, spatial_frequency, travel, spacing,
                         ghosts, normalize, ghost_coverage)

    def goal_keys(self) -> Tuple[Tuple[str, ...], Tuple[str, ...]]:
        """The window amplitudes as ``A1..AW`` (the gait's) and the twists as ``phi1..phiW``.

        :return: (amplitude names, twist names).
        """
        return tuple(f'A{j + 1}' for j in range(self.n_windows)), self.names

    def _reset_frozen(self) -> None:
        amps = self._gait.window_amplitude_array(self.n_windows)
        self._frozen = np.full(self.n_tail, float(self.nominal(self._gait, 0.0)[-1]))
        self._frozen_amp = np.full(self.n_tail, float(amps[-1]))

    def _update_frozen_column(self) -> None:
        pass

    def _hand_out(self, values: np.ndarray) -> None:
        super()._hand_out(values)
        if self.n_tail:
            self._frozen_amp[1:] = self._frozen_amp[:-1].copy()
            self._frozen_amp[0] = self._gait.window_amplitude_array(self.n_windows)[-1]

    def _take_back(self) -> None:
        super()._take_back()
        if self.n_tail:
            self._frozen_amp[:-1] = self._frozen_amp[1:].copy()

    def _lattice_values(self, sigma: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Amplitude and twist of every lattice window (ghosts included)."""
        amps = self._gait.window_amplitude_array(self.n_windows)
        a = self._proj @ amps
        phi = self._proj @ np.asarray(sigma, dtype=float)
        if self.n_tail:
            a[-self.n_tail:] = self._frozen_amp
            phi[-self.n_tail:] = self._frozen
        return a / self.normalization, phi

    def amplitude_envelope(self, sigma: np.ndarray, phase: float,
                           arc_length: Optional[np.ndarray] = None) -> np.ndarray:
        """sum_k A_k G_k(s): the amplitude before it is split between the two planes."""
        s = self.s if arc_length is None else np.asarray(arc_length, dtype=float)
        mu = self.lattice0 + self._offset(phase)
        g = np.exp(-(s[:, None] - mu[None, :]) ** 2 / (2.0 * self.width ** 2))
        return g @ self._lattice_values(sigma)[0]

    def evaluate(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """Eqs. (17)-(18)."""
        a, phi = self._lattice_values(sigma)
        g = self._gaussians(phase)
        car, _ = self._carrier(phase)
        return car * (self._plane0 * (g @ (a * np.cos(phi))) +
                      self._plane1 * (g @ (a * np.sin(phi))))

    def _weighted(self, g: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """sum over lattice of G * d(A trig(phi))/dphi, mapped to the W parameters."""
        a, phi = self._lattice_values(sigma)
        d0 = g @ (self._proj * (-a * np.sin(phi))[:, None])
        d1 = g @ (self._proj * (a * np.cos(phi))[:, None])
        return self._plane0[:, None] * d0 + self._plane1[:, None] * d1

    def jacobian(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """dtheta_i/dphi_k = carrier_i A_k G_ik (-sin phi_k | cos phi_k) by plane."""
        car, _ = self._carrier(phase)
        return car[:, None] * self._weighted(self._gaussians(phase), sigma)

    def _jacobian_series(self, phase: float, order: int, sigma: np.ndarray = None
                         ) -> np.ndarray:
        g, dg, ddg = self._gaussian_derivatives(phase)
        car, dcar = self._carrier(phase)
        base, d1 = self._weighted(g, sigma), self._weighted(dg, sigma)
        if order == 1:
            return dcar[:, None] * base + car[:, None] * d1
        return -car[:, None] * base + 2.0 * dcar[:, None] * d1 + \
            car[:, None] * self._weighted(ddg, sigma)

    def jacobian_phase_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """dJ/dphase, analytic."""
        return self._jacobian_series(phase, 1, sigma)

    def jacobian_phase_second_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """d2J/dphase2, analytic."""
        return self._jacobian_series(phase, 2, sigma)

    def nominal(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """sigma_0 = the gait's twists, else the configured ones (zeros: the planar wave).

        The same read-only array is returned while the gait is unchanged.
        """
        if not gait.window_twists:
            return self._twists
        if gait is not self._nominal_twists_gait:
            twists = np.asarray(gait.window_twists, dtype=float)
            if twists.shape != (self.n_windows,):
                raise ValueError(f'window_twists has {twists.size} entries, the shape function '
                                 f'has {self.n_windows} windows')
            self._nominal_twists = _read_only(twists.copy())
            self._nominal_twists_gait = gait
        return self._nominal_twists
