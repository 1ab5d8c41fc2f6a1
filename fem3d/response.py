r"""Free damped response of the 3D solid after an impact, by modal superposition.

The impact is a force pulse on the ``impact`` face, F(t) = f g(t), of resultant impulse
J = ∫g dt along the striker's direction d (the −z axis tilted by ``tilt_deg`` toward the
azimuth ``direction_deg``), with the half-sine time law

.. math::

    g(t) = \frac{\pi J}{2T}\sin\frac{\pi t}{T}\quad (0 \le t \le T), \qquad 0 \text{ after}.

Over the face the traction is linear, p(r) = F/A + (r − r_c)ᵀ a, with a = F I⁻¹(e − r_c)
(I the face's second-moment tensor about its centroid r_c), so that the resultant acts at the
eccentricity e = ``eccentricity`` (cos φ, sin φ) from the axis: the statically equivalent load
of an off-centre striker (tension is allowed where e exceeds the kern; by Saint-Venant the
response away from the face depends on the resultant and its moment only). The consistent
load vector f = ∫ Nᵀ p d dA is integrated exactly on the face's P1/P2 basis.

Damping is Rayleigh, C = αM + βK (:mod:`chisel.damping.rayleigh`), so the M-orthonormal modes
φ_i stay uncoupled: η̈_i + 2ξ_iω_i η̇_i + ω_i² η_i = (φ_iᵀ f) g(t), ξ_i = α/(2ω_i) + βω_i/2.
With the poles s_{1,2} = −ξω ± ω√(ξ²−1) the impulse response is h(t) = (e^{s_1 t} −
e^{s_2 t})/(s_1 − s_2), and the Duhamel integral of the half-sine is, exactly,

.. math::

    \eta_i(t) = \frac{G\,(\phi_i^T f)}{s_1 - s_2}\left[Q(s_1, t) - Q(s_2, t)\right],\quad
    Q(s, t) = e^{st}\!\int_0^{\min(t,T)}\! e^{-s\tau}\sin\Omega\tau\,d\tau,\quad \Omega=\pi/T,

Q in closed form with complex exponentials (no time stepping; under- and overdamped modes
alike). Every mode below the cutoff is kept; :func:`modes_below` proves none is missed by the
Sylvester inertia count of K − ω_c² M.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from chisel.damping import RayleighCoefficients, damped_modes
from chisel.fem3d.modal import (
    Assembly,
    Modes3D,
    modes_below_cutoff,
)
from numpy.typing import ArrayLike, NDArray

log = logging.getLogger(__name__)

#: Default pulse duration as a fraction of the period 1/f_c of the highest mode kept. The
#: half-sine's spectrum |cos(πfT)/(1 − 4f²T²)| (1 at DC) is 0.52 at f_c and 0.033 at 2 f_c: it
#: drives every mode kept and little above, so the cutoff check converges.
PULSE_PERIOD_FRACTION = 0.8


@dataclass(frozen=True, kw_only=True)
class Impact:
    """The striker's blow: impulse, duration, eccentricity and tilt (SI, angles in degrees)."""

    impulse: float = 1e-2  #: J [N s], positive toward the clamp (compression first)
    duration: float  #: T of the half-sine [s]
    eccentricity: float = 0.0  #: distance of the resultant from the axis [m]
    tilt_deg: float = 0.0  #: angle of the force from the −z axis [deg]
    direction_deg: float = 90.0  #: azimuth of the eccentricity and of the tilt [deg]

    def __post_init__(self) -> None:
        if not self.duration > 0.0:
            raise ValueError(f"pulse duration must be > 0 s, got {self.duration}")
        if not self.eccentricity >= 0.0:
            raise ValueError(f"eccentricity must be >= 0 m, got {self.eccentricity}")
        if not 0.0 <= self.tilt_deg < 90.0:
            raise ValueError(f"tilt must be in [0, 90) degrees, got {self.tilt_deg}")

    @property
    def force_direction(self) -> NDArray[np.float64]:
        """Unit vector d of the force (−z for a straight blow)."""
        t, p = math.radians(self.tilt_deg), math.radians(self.direction_deg)
        return np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), -math.cos(t)])

    @property
    def offset(self) -> NDArray[np.float64]:
        """Eccentricity vector e in the face plane [m], (2,)."""
        p = math.radians(self.direction_deg)
        return self.eccentricity * np.array([math.cos(p), math.sin(p)])

    def force(self, t: ArrayLike) -> NDArray[np.float64]:
        """g(t) [N]: the half-sine of impulse J."""
        t = np.asarray(t, float)
        on = (t >= 0.0) & (t <= self.duration)
        peak = math.pi * self.impulse / (2.0 * self.duration)
        return np.where(on, peak * np.sin(math.pi * t / self.duration), 0.0)


def default_duration(cutoff_hz: float) -> float:
    """The default pulse duration [s]: :data:`PULSE_PERIOD_FRACTION` / f_c."""
    return PULSE_PERIOD_FRACTION / cutoff_hz


def impact_load(assembly: Assembly, impact: Impact, *, face: str = "impact") -> NDArray:
    """Consistent nodal forces f (``basis.N``,) of a unit resultant [N] on boundary ``face``."""
    from skfem import ElementVector, FacetBasis, LinearForm, asm

    m = assembly.mesh
    if face not in (m.boundaries or {}):
        raise ValueError(f"mesh has no boundary {face!r}; it has {sorted(m.boundaries or {})}")
    fb = FacetBasis(m, ElementVector(assembly.basis.elem.elem), facets=m.boundaries[face],
                    intorder=2 * assembly.order + 1)
    x, y = (c.ravel() for c in np.asarray(fb.global_coordinates())[:2])
    w = fb.dx.ravel()
    area = w.sum()
    rc = np.array([x @ w, y @ w]) / area
    reach = float(np.hypot(x, y).max())
    if impact.eccentricity > reach:
        raise ValueError(f"eccentricity {impact.eccentricity * 1e3:g} mm lies outside the "
                         f"{face} face (it reaches {reach * 1e3:.3g} mm from the axis)")
    r = np.vstack([x - rc[0], y - rc[1]])
    inertia = (r * w) @ r.T
    slope = np.linalg.solve(inertia, impact.offset - rc)
    d = impact.force_direction

    @LinearForm
    def traction(v, w_):
        X, Y = w_.x[0], w_.x[1]
        p = 1.0 / area + (X - rc[0]) * slope[0] + (Y - rc[1]) * slope[1]
        return p * (d[0] * v[0] + d[1] * v[1] + d[2] * v[2])

    return asm(traction, fb)


def modes_below(assembly: Assembly, cutoff_hz: float, *, factorization: str = "pardiso",
                ) -> Modes3D:
    """Every elastic mode below ``cutoff_hz``, proved complete by the inertia count.

    Raises
    ------
    ModalSolveError
        If the modes computed below the cutoff are fewer than the inertia count says.
    """
    if not cutoff_hz > 0.0:
        raise ValueError(f"cutoff must be > 0 Hz, got {cutoff_hz}")
    modes, cutoff_hz, count = modes_below_cutoff(assembly, cutoff_hz, extra=1,
                                                 factorization=factorization)
    if count - assembly.n_rigid_modes < 1:
        raise ValueError(f"no elastic mode below the cutoff {cutoff_hz:.6g} Hz")
    return modes


def _poles(coefficients: RayleighCoefficients, omega: NDArray) -> tuple[NDArray, NDArray]:
    """(s_1, s_2) of every mode; conjugate when underdamped, real when overdamped."""
    xi = coefficients.damping_ratios(omega)
    root = omega * np.sqrt((xi**2 - 1.0).astype(complex))
    root = np.where(np.abs(root) < 1e-9 * omega, 1e-9 * omega, root)  # critical: the limit
    return -xi * omega + root, -xi * omega - root


def _q(s: NDArray, t: NDArray, duration: float) -> NDArray[np.complex128]:
    """Q(s, t) of the module docstring, (n_modes, n_t), as ∫₀^τ e^{s(t−τ')} sin Ωτ' dτ'.

    Written with e^{s(t−τ)} and e^{st} (τ = min(t, T) ≤ t, Re s < 0), which never overflow.
    """
    omega = math.pi / duration
    t = t[None, :]
    tau = np.minimum(t, duration)
    s = s[:, None]
    late, early = np.exp(s * (t - tau)), np.exp(s * t)

    def part(b: complex) -> NDArray:
        return (np.exp(b * tau) * late - early) / (b - s)

    return (part(1j * omega) - part(-1j * omega)) / 2j


def modal_coordinates(omega: ArrayLike, participation: ArrayLike,
                      coefficients: RayleighCoefficients, impact: Impact,
                      t: ArrayLike) -> NDArray[np.float64]:
    """η_i(t) [m √kg] of the modes ω_i [rad/s] with modal forces φ_iᵀ f per newton, exactly.

    Returns
    -------
    ndarray, (n_modes, n_t)
    """
    omega, t = np.asarray(omega, float), np.asarray(t, float)
    s1, s2 = _poles(coefficients, omega)
    peak = math.pi * impact.impulse / (2.0 * impact.duration)
    gain = peak * np.asarray(participation, float) / (s1 - s2)
    eta = gain[:, None] * (_q(s1, t, impact.duration) - _q(s2, t, impact.duration))
    return eta.real


def free_amplitudes(omega: ArrayLike, participation: ArrayLike,
                    coefficients: RayleighCoefficients, impact: Impact) -> NDArray:
    """|η_i| of the free decay after the pulse, η_i(t) = |A_i| e^{−ξωt} cos(ω*t + θ_i), (n,).

    Extrapolated to t = 0 (overdamped modes: the slow root's coefficient).
    """
    omega = np.asarray(omega, float)
    s1, s2 = _poles(coefficients, omega)
    T = np.array([impact.duration])
    peak = math.pi * impact.impulse / (2.0 * impact.duration)
    gain = peak * np.asarray(participation, float) / (s1 - s2)
    c1 = _q(s1, T, impact.duration)[:, 0] * np.exp(-s1 * impact.duration)
    under = np.abs(s1.imag) > 0
    return np.where(under, 2.0 * np.abs(gain * c1), np.abs(gain * c1))


@dataclass(frozen=True)
class ModalResponse:
    """The damped modal response of one solid to one impact, ready for any linear output."""

    modes: Modes3D  #: the modes kept (all below the cutoff)
    coefficients: RayleighCoefficients  #: α [1/s], β [s]
    impact: Impact  #: the blow
    participation: NDArray[np.float64]  #: φ_iᵀ f per newton of resultant [1/√kg], (n,)
    cutoff_hz: float  #: modes below this were kept [Hz]

    @property
    def damping_ratios(self) -> NDArray[np.float64]:
        """ξ_i = α/(2ω_i) + βω_i/2 of the modes kept, (n,)."""
        return damped_modes(self.coefficients, self.modes.omega).damping_ratios

    def output(self, row: NDArray[np.float64], t: ArrayLike, *,
               below_hz: float | None = None) -> NDArray[np.float64]:
        """y(t) = Σ_i (row·φ_i) η_i(t) over the modes below ``below_hz`` (default: the cutoff)."""
        keep = self._keep(below_hz)
        eta = modal_coordinates(self.modes.omega[keep], self.participation[keep],
                                self.coefficients, self.impact, t)
        return (row @ self.modes.shapes[:, keep]) @ eta

    def output_amplitudes(self, row: NDArray[np.float64]) -> NDArray[np.float64]:
        """Signed free-decay amplitude of each mode in y = row·u, (n,) [units of y]."""
        gains = row @ self.modes.shapes
        eta = free_amplitudes(self.modes.omega, self.participation, self.coefficients,
                              self.impact)
        return gains * eta * np.sign(self.participation)

    def _keep(self, below_hz: float | None) -> NDArray[np.bool_]:
        return self.modes.frequencies_hz < (self.cutoff_hz if below_hz is None else below_hz)


def modal_response(modes: Modes3D, coefficients: RayleighCoefficients, impact: Impact, *,
                   cutoff_hz: float, face: str = "impact") -> ModalResponse:
    """The :class:`ModalResponse` of ``modes`` (all below ``cutoff_hz``) to ``impact``."""
    load = impact_load(modes.assembly, impact, face=face)
    return ModalResponse(modes=modes, coefficients=coefficients, impact=impact,
                         participation=modes.shapes.T @ load, cutoff_hz=cutoff_hz)


def sample_times(duration: float, sample_rate: float) -> NDArray[np.float64]:
    """t = 0, 1/fs, ..., ``duration`` [s]."""
    if not duration > 0.0 or not sample_rate > 0.0:
        raise ValueError(f"duration and sample_rate must be > 0, got {duration} s, "
                         f"{sample_rate} Hz")
    return np.arange(round(duration * sample_rate) + 1) / sample_rate


def relative_change(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """‖a − b‖ / ‖b‖ (RMS change of a signal) [-]."""
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))

