"""Closed-form rotordynamics references: uniform beams, the Jeffcott rotor, the overhung disk.

Independent of the package under test (numpy and scipy only), for tests that check the shaft, disk and
bearing model against textbook solutions. Units are SI; frequencies are returned in Hz, speeds taken in
rad/s. Each function names its source; ``tests/data/rotor_references.json`` holds ROSS's numbers for the
same cases (``closed_form_checks``), so the two independent references are checked against each other.

Conventions (those of ROSS and of Friswell et al. 2010): the shaft runs along +z and spins at +Omega
about +z; a *forward* whirl orbit turns in the sense of the spin (x towards y), a *backward* one against
it. In the x-z plane the slope is ``psi = du_x/dz``; a bearing acts on the shaft with ``F = -K u``.

References
----------
- Blevins, R. D., Formulas for Natural Frequency and Mode Shape, Van Nostrand Reinhold 1979, Table 8-1
  (Euler-Bernoulli beams).
- Timoshenko, S. P., On the correction for shear of the differential equation for transverse vibrations
  of prismatic bars, Phil. Mag. 41 (1921) 744-746; Han, S. M., Benaroya, H., Wei, T., Dynamics of
  transversely vibrating beams using four engineering theories, J. Sound Vib. 225(5) (1999) 935-988
  (the Timoshenko frequency equation of the hinged-hinged beam, eq. for the "Timoshenko" model).
- Cowper, G. R., The shear coefficient in Timoshenko's beam theory, J. Appl. Mech. 33 (1966) 335-340;
  Hutchinson, J. R., Shear coefficients for Timoshenko beam theory, J. Appl. Mech. 68 (2001) 87-92.
- Pestel, E. C., Leckie, F. A., Matrix Methods in Elastomechanics, McGraw-Hill 1963 (transfer matrices).
- Friswell, M. I., Penny, J. E. T., Garvey, S. D., Lees, A. W., Dynamics of Rotating Machines, Cambridge
  University Press 2010, ch. 3 (Jeffcott rotor, gyroscopic moments of a disk, forward and backward
  whirl) and ch. 5 (bearings as springs in series with the shaft).
- Young, W. C., Budynas, R. G., Roark's Formulas for Stress and Strain, 7th ed., McGraw-Hill 2002,
  Table 8.1 (deflections of simply supported and overhanging beams, shear deflection).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

#: Roots beta_n L of cos(x) cosh(x) = 1, the free-free Euler-Bernoulli beam (Blevins 1979, Table 8-1).
FREE_FREE_ROOTS = (4.730040744862704, 7.853204624095838, 10.995607838001671)


def circular_section(diameter: float, bore: float = 0.0) -> tuple[float, float]:
    """Area [m^2] and second moment of area [m^4] of a (hollow) circular section.

    Examples
    --------
    >>> A, I = circular_section(0.02)
    >>> round(A * 1e6, 4), round(I * 1e12, 1)      # pi d^2/4 = 314.16 mm^2, pi d^4/64 = 7854.0 mm^4
    (314.1593, 7854.0)
    """
    A = np.pi * (diameter**2 - bore**2) / 4.0
    second_moment = np.pi * (diameter**4 - bore**4) / 64.0
    return float(A), float(second_moment)


def shear_coefficient_cowper(poisson: float, bore_ratio: float = 0.0) -> float:
    """Cowper's (1966) shear coefficient of a hollow circular section, ``m = bore / diameter``.

    ``kappa = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu) (1 + m^2)^2 + (20 + 12 nu) m^2)``; for the solid
    section ``6 (1 + nu) / (7 + 6 nu)``. This is the coefficient ROSS uses by default.

    Examples
    --------
    >>> round(shear_coefficient_cowper(0.3), 4)     # 7.8 / 8.8
    0.8864
    """
    m2 = bore_ratio**2
    r12 = (1.0 + m2) ** 2
    return 6.0 * (1.0 + poisson) * r12 / ((7.0 + 6.0 * poisson) * r12 + (20.0 + 12.0 * poisson) * m2)


def shear_coefficient_hutchinson(poisson: float) -> float:
    """Hutchinson's (2001) shear coefficient of a solid circular section, ``6 (1 + nu)^2 / (7 + 12 nu + 4 nu^2)``.

    The value that agrees best with the exact elastodynamic solutions of a solid cylinder (Hutchinson
    2001, and Stephen's discussion of it, J. Appl. Mech. 68 (2001) 959), so the one a 3-D solid model is
    expected to follow.

    Examples
    --------
    >>> round(shear_coefficient_hutchinson(0.3), 4)  # 10.14 / 10.96
    0.9252
    """
    return 6.0 * (1.0 + poisson) ** 2 / (7.0 + 12.0 * poisson + 4.0 * poisson**2)


def euler_bernoulli_simply_supported(n: int, length: float, E: float, second_moment: float, mass_per_length: float):
    """n-th bending frequency [Hz] of a simply supported Euler-Bernoulli beam: ``(n pi / L)^2 sqrt(EI / mu) / 2 pi``.

    Blevins (1979), Table 8-1, case "pinned-pinned".

    Examples
    --------
    >>> f1 = euler_bernoulli_simply_supported(1, 1.0, 1.0, 1.0, 1.0)
    >>> round(f1, 6) == round(np.pi / 2, 6)          # pi^2 / (2 pi)
    True
    """
    k = n * np.pi / length
    return float(k**2 * np.sqrt(E * second_moment / mass_per_length) / (2.0 * np.pi))


def euler_bernoulli_free_free(n: int, length: float, E: float, second_moment: float, mass_per_length: float):
    """n-th (n = 1..3) elastic bending frequency [Hz] of a free-free Euler-Bernoulli beam.

    ``(beta_n L)^2 / L^2 sqrt(EI / mu) / 2 pi`` with the roots of ``cos x cosh x = 1`` (Blevins 1979,
    Table 8-1, case "free-free": 4.73004, 7.85320, 10.99561).

    Examples
    --------
    >>> round(euler_bernoulli_free_free(1, 1.0, 1.0, 1.0, 1.0) * 2 * np.pi, 3)   # 4.73004^2
    22.373
    """
    beta = FREE_FREE_ROOTS[n - 1] / length
    return float(beta**2 * np.sqrt(E * second_moment / mass_per_length) / (2.0 * np.pi))


def timoshenko_simply_supported(
    n: int, length: float, E: float, G: float, kappa: float, density: float, area: float, second_moment: float
) -> float:
    """n-th bending frequency [Hz] of a simply supported Timoshenko beam, the exact frequency equation.

    With ``w = W sin(k x)``, ``psi = Psi cos(k x)``, ``k = n pi / L``, Timoshenko's two equations give
    (Han, Benaroya & Wei 1999, hinged-hinged Timoshenko beam)::

        rho^2 I / (kappa G) w^4 - (rho A + rho I k^2 + rho E I k^2 / (kappa G)) w^2 + E I k^4 = 0,

    whose lower root is the bending frequency (the upper one is the shear mode of the second spectrum).
    Shear and rotary inertia lower it by about ``1/2 (k r)^2 (1 + E / (kappa G))`` relative to
    Euler-Bernoulli, ``r`` the radius of gyration.

    Examples
    --------
    Slender limit (``kappa G -> inf``, ``rho I -> 0``) returns Euler-Bernoulli:

    >>> eb = euler_bernoulli_simply_supported(1, 1.0, 2e23, 3e-19, 7850 * 2e-3)      # E I = 6e4 N m^2
    >>> ti = timoshenko_simply_supported(1, 1.0, 2e23, 1e30, 1.0, 7850, 2e-3, 3e-19)
    >>> abs(ti / eb - 1) < 1e-6
    True
    """
    k = n * np.pi / length
    kg = kappa * G
    a = density**2 * second_moment / kg
    b = density * area + density * second_moment * k**2 + density * E * second_moment * k**2 / kg
    c = E * second_moment * k**4
    # the smaller root of a x^2 - b x + c = 0 in x = w^2, written to avoid cancellation
    w2 = 2.0 * c / (b + np.sqrt(b * b - 4.0 * a * c))
    return float(np.sqrt(w2) / (2.0 * np.pi))


def timoshenko_field_matrix(
    omega: float, length: float, E: float, G: float, kappa: float, density: float, area: float, second_moment: float
) -> np.ndarray:
    """Transfer (field) matrix of a uniform Timoshenko beam at circular frequency ``omega``.

    State ``y = [w, psi, M, Q]`` (deflection, section rotation, bending moment ``E I psi'``, shear force
    ``kappa G A (w' - psi)``); harmonic motion turns Timoshenko's equations into ``y' = A y`` with
    ``w' = psi + Q / (kappa G A)``, ``psi' = M / (E I)``, ``M' = -Q - rho I omega^2 psi``,
    ``Q' = -rho A omega^2 w``, so ``y(L) = expm(A L) y(0)`` exactly (Pestel & Leckie 1963).

    Examples
    --------
    At rest the matrix is the static beam: a moment at one end of a free length ``L`` turns the section
    there by ``M L / EI`` relative to the other end.

    >>> T = timoshenko_field_matrix(0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    >>> float(T[1, 2])
    2.0
    """
    kga = kappa * G * area
    A = np.array(
        [
            [0.0, 1.0, 0.0, 1.0 / kga],
            [0.0, 0.0, 1.0 / (E * second_moment), 0.0],
            [0.0, -density * second_moment * omega**2, 0.0, -1.0],
            [-density * area * omega**2, 0.0, 0.0, 0.0],
        ]
    )
    return expm(A * length)


def timoshenko_beam_frequencies(
    ends: str,
    count: int,
    length: float,
    E: float,
    G: float,
    kappa: float,
    density: float,
    area: float,
    second_moment: float,
) -> np.ndarray:
    """The first ``count`` elastic bending frequencies [Hz] of a uniform Timoshenko beam, exact.

    ``ends`` is ``"free-free"`` (``M = Q = 0`` at both ends) or ``"simply-supported"`` (``w = M = 0``).
    The roots of the boundary determinant of :func:`timoshenko_field_matrix` are bracketed on a
    frequency grid and refined with Brent's method; below the second-spectrum cut-off
    ``sqrt(kappa G A / (rho I))`` they are the bending modes. Euler-Bernoulli is the limit
    ``kappa G -> inf``, ``rho I -> 0``.

    Examples
    --------
    A slender free-free beam (shear and rotary inertia negligible) returns the Euler-Bernoulli roots
    4.730, 7.853, 10.996 (Blevins 1979, Table 8-1):

    >>> f = timoshenko_beam_frequencies("free-free", 3, 1.0, 1e12, 1e12, 1.0, 1.0, 1.0, 1e-12)  # E I = rho A = 1
    >>> np.round(np.sqrt(2 * np.pi * f), 3)
    array([ 4.73 ,  7.853, 10.996])
    """
    if ends == "free-free":
        rows, cols = [2, 3], [0, 1]
    elif ends == "simply-supported":
        rows, cols = [0, 2], [1, 3]
    else:
        raise ValueError(f"ends must be 'free-free' or 'simply-supported', got {ends!r}")
    args = (length, E, G, kappa, density, area, second_moment)

    def boundary_determinant(omega: float) -> float:
        T = timoshenko_field_matrix(omega, *args)
        return float(np.linalg.det(T[np.ix_(rows, cols)]))

    # grid step from the Euler-Bernoulli spacing of the roots (beta L steps of about pi)
    omega_1 = (np.pi / length) ** 2 * np.sqrt(E * second_moment / (density * area))
    grid = omega_1 * np.linspace(0.05, (count + 2.0) ** 2, 60 * (count + 2))
    values = [boundary_determinant(w) for w in grid]
    roots = []
    for w0, w1, v0, v1 in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if v0 * v1 < 0.0:
            roots.append(brentq(boundary_determinant, w0, w1, xtol=1e-12 * w1, rtol=1e-14))
        if len(roots) == count:
            break
    if len(roots) < count:
        raise ValueError(f"found only {len(roots)} of {count} roots below {grid[-1]:.4g} rad/s")
    return np.asarray(roots) / (2.0 * np.pi)


def midspan_shaft_stiffness(span: float, E: float, second_moment: float, kappa_g_area: float = np.inf) -> float:
    """Stiffness [N/m] of a simply supported massless shaft under a central load.

    ``1 / (L^3 / (48 E I) + L / (4 kappa G A))``: the bending deflection of Roark (2002), Table 8.1,
    case 1e, plus the shear deflection ``F L / (4 kappa G A)`` of the same beam; ``kappa_g_area = inf``
    gives the Euler-Bernoulli value ``48 E I / L^3`` of the Jeffcott rotor (Friswell et al. 2010, ch. 3).

    Examples
    --------
    >>> midspan_shaft_stiffness(1.0, 1.0, 1.0)
    48.0
    """
    return float(1.0 / (span**3 / (48.0 * E * second_moment) + span / (4.0 * kappa_g_area)))


def jeffcott_frequencies(
    mass: float, shaft_stiffness: float, bearing_kx: float = np.inf, bearing_ky: float = np.inf
) -> tuple[float, float]:
    """Natural frequencies [Hz] of a Jeffcott rotor along x and along y.

    A disk of ``mass`` at midspan of a massless shaft (midspan stiffness ``shaft_stiffness``, e.g.
    :func:`midspan_shaft_stiffness`) on two equal bearings, each of stiffness ``bearing_kx`` along x and
    ``bearing_ky`` along y (``inf`` = rigid). The two bearings act in parallel and in series with the
    shaft, ``k = 1 / (1 / k_s + 1 / (2 k_b))`` (Friswell et al. 2010, ch. 3 and 5). The midspan disk does
    not tilt in these modes, so its inertias and the speed do not enter; with ``kx != ky`` the modes are
    two straight-line whirls, along x and along y.

    Examples
    --------
    >>> fx, fy = jeffcott_frequencies(1.0, (2 * np.pi) ** 2, bearing_kx=np.inf, bearing_ky=(2 * np.pi) ** 2 / 2)
    >>> round(fx, 12), round(fy, 12)               # 1 Hz rigid; bearings pair = shaft stiffness: 1/sqrt(2)
    (1.0, 0.707106781187)
    """
    freqs = []
    for kb in (bearing_kx, bearing_ky):
        k = 1.0 / (1.0 / shaft_stiffness + 1.0 / (2.0 * kb))
        freqs.append(float(np.sqrt(k / mass) / (2.0 * np.pi)))
    return freqs[0], freqs[1]


def cantilever_tip_stiffness(length: float, E: float, second_moment: float) -> np.ndarray:
    """2x2 stiffness of the free end of a clamped massless Euler-Bernoulli cantilever: ``[u, psi] -> [F, M]``.

    ``E I / a^3 [[12, -6 a], [-6 a, 4 a^2]]``, the inverse of the tip flexibility
    ``[[a^3/3, a^2/2], [a^2/2, a]] / (E I)`` (Roark 2002, Table 8.1, cases 1a and 3a).

    Examples
    --------
    >>> cantilever_tip_stiffness(1.0, 1.0, 1.0)
    array([[12., -6.],
           [-6.,  4.]])
    """
    a = length
    return E * second_moment / a**3 * np.array([[12.0, -6.0 * a], [-6.0 * a, 4.0 * a * a]])


def overhang_tip_stiffness(
    span: float,
    overhang: float,
    E: float,
    second_moment: float,
    bearing_near: float = np.inf,
    bearing_far: float = np.inf,
) -> np.ndarray:
    """2x2 stiffness ``[u, psi] -> [F, M]`` of the free end of a massless shaft overhanging two supports.

    Supports at z = 0 (``bearing_far``, away from the disk) and z = ``span`` (``bearing_near``), the free
    end at z = span + overhang; supports are radial springs without tilt stiffness (``inf`` = pinned).
    Beam flexibility of the overhanging beam (Roark 2002, Table 8.1; Euler-Bernoulli)::

        u   = F a^2 (L + a) / (3 E I) + M a (2 L + 3 a) / (6 E I)
        psi = F a (2 L + 3 a) / (6 E I) + M (L + 3 a) / (3 E I)

    plus the rigid motion of the shaft on the support springs under the support reactions.

    Examples
    --------
    Without a span the overhang is a cantilever clamped between two pinned supports:

    >>> np.allclose(overhang_tip_stiffness(1e-9, 1.0, 1.0, 1.0), cantilever_tip_stiffness(1.0, 1.0, 1.0))
    True
    """
    L, a, EI = span, overhang, E * second_moment
    beam = np.array(
        [
            [a * a * (L + a) / (3.0 * EI), a * (2.0 * L + 3.0 * a) / (6.0 * EI)],
            [a * (2.0 * L + 3.0 * a) / (6.0 * EI), (L + 3.0 * a) / (3.0 * EI)],
        ]
    )
    # support reactions on the shaft for a unit tip force and a unit tip moment (statics), and the
    # shaft's rigid displacement on the springs, u_i = -P_i / k_i, carried to the tip
    support = np.zeros((2, 2))
    for column, (p_far, p_near) in enumerate(((a / L, -(L + a) / L), (1.0 / L, -1.0 / L))):
        u_far = -p_far / bearing_far
        u_near = -p_near / bearing_near
        slope = (u_near - u_far) / L
        support[:, column] = (u_near + slope * a, slope)
    return np.linalg.inv(beam + support)


def overhang_tip_stiffness_timoshenko(
    span: float,
    overhang: float,
    E: float,
    G: float,
    kappa: float,
    area: float,
    second_moment: float,
    bearing_near: float = np.inf,
    bearing_far: float = np.inf,
) -> np.ndarray:
    """:func:`overhang_tip_stiffness` of a massless Timoshenko shaft: ``[w, psi] -> [F, M]`` at the free end.

    ``psi`` is the section rotation (the one a disk on the section turns with). The static field matrices
    of :func:`timoshenko_field_matrix` (``omega = 0``) carry ``[w, psi, M, Q]`` from the free end at the far
    support (z = 0, ``M = Q = 0``) over the span and the overhang; each support is a radial spring whose
    reaction ``R = -k w`` drops the shear force by ``R`` (or a pin, ``w = 0``, ``inf``); at the free end
    ``M`` and ``Q`` are the applied moment and force (Pestel & Leckie 1963). Shear adds
    ``a (L + a) / (L kappa G A)`` to the tip's translational flexibility on pinned supports (the overhang's
    shear force ``F`` over ``a``, and the span's ``F a / L`` turning the overhang about the near support).

    Examples
    --------
    Without shear flexibility it is the Euler-Bernoulli result:

    >>> A, I = circular_section(0.03)
    >>> eb = overhang_tip_stiffness(0.4, 0.15, 210e9, I, 5e6, 5e6)
    >>> np.allclose(overhang_tip_stiffness_timoshenko(0.4, 0.15, 210e9, 1e30, 1.0, A, I, 5e6, 5e6), eb, rtol=1e-9)
    True
    >>> kga = 0.9 * 80e9 * A
    >>> f_t = np.linalg.inv(overhang_tip_stiffness_timoshenko(0.4, 0.15, 210e9, 80e9, 0.9, A, I))
    >>> f_eb = np.linalg.inv(overhang_tip_stiffness(0.4, 0.15, 210e9, I))
    >>> round(float((f_t - f_eb)[0, 0] * kga / (0.15 * 0.55 / 0.4)), 9)
    1.0
    """
    L, a = span, overhang
    field_span = timoshenko_field_matrix(0.0, L, E, G, kappa, 1.0, area, second_moment)
    field_overhang = timoshenko_field_matrix(0.0, a, E, G, kappa, 1.0, area, second_moment)
    # unknowns x = [w(0), psi(0), R_far, R_near] (support reactions on the shaft); states are linear in x
    start = np.zeros((4, 4))
    start[0, 0] = start[1, 1] = 1.0
    start[3, 2] = -1.0
    near = field_span @ start  # just before the near support
    reaction = np.zeros((4, 4))
    reaction[3, 3] = -1.0
    tip = field_overhang @ (near + reaction)

    def support(k: float, w_row: np.ndarray, r_index: int) -> np.ndarray:
        if np.isinf(k):
            return w_row
        row = k * w_row
        row[r_index] += 1.0
        return row

    equations = np.vstack([support(bearing_far, start[0], 2), support(bearing_near, near[0], 3), tip[2], tip[3]])
    # right-hand sides: a unit tip force (Q = 1), a unit tip moment (M = 1)
    loads = np.zeros((4, 2))
    loads[3, 0] = loads[2, 1] = 1.0
    flexibility = tip[:2] @ np.linalg.solve(equations, loads)
    return np.linalg.inv(flexibility)


def overhung_disk_whirl(
    mass: float, diametral_inertia: float, polar_inertia: float, tip_stiffness: np.ndarray, speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Forward and backward whirl frequencies [Hz] of a rigid disk on a massless isotropic shaft at ``speed``.

    Translation ``u`` and tilt ``psi`` of the disk per plane, tip stiffness ``K`` (2x2, e.g.
    :func:`cantilever_tip_stiffness` or :func:`overhang_tip_stiffness`). With the disk's gyroscopic
    moments ``J_d theta'' + J_p Omega psi' = M_x``, ``J_d psi'' - J_p Omega theta' = M_y`` (Friswell et
    al. 2010, ch. 3), a circular whirl at ``omega`` (forward if ``omega > 0``) makes the tilt stiffness
    ``k22 - J_d omega^2 + J_p Omega omega``, so the whirl frequencies are the real roots of

        m J_d w^4 - m J_p Omega w^3 - (k11 J_d + m k22) w^2 + k11 J_p Omega w + (k11 k22 - k12^2) = 0:

    the positive roots are the two forward whirls, the negative ones (as magnitudes) the two backward
    whirls; at rest they pair up. The speed-dependent "Stodola-Green rotor" of Green (1948), Friswell et
    al. (2010) ch. 3.

    Examples
    --------
    A disk with no tilt coupling (k12 = 0): the translation mode stays at sqrt(k11 / m), the tilt mode of
    a thin disk (J_p = 2 J_d) whirls forward at ``(J_p Omega + sqrt(J_p^2 Omega^2 + 4 J_d k22)) / (2 J_d)``:

    >>> fwd, bwd = overhung_disk_whirl(1.0, 1.0, 2.0, np.diag([(2 * np.pi) ** 2, 3.0]), 1.0)
    >>> np.round(fwd * 2 * np.pi, 6)                # 1 Hz and (2 + sqrt(4 + 12)) / 2 = 3 rad/s
    array([3.      , 6.283185])
    >>> np.round(bwd * 2 * np.pi, 6)                # (-2 + 4) / 2 = 1 rad/s
    array([1.      , 6.283185])
    """
    k11, k12, k22 = tip_stiffness[0, 0], tip_stiffness[0, 1], tip_stiffness[1, 1]
    m, jd, jp = mass, diametral_inertia, polar_inertia
    coefficients = [m * jd, -m * jp * speed, -(k11 * jd + m * k22), k11 * jp * speed, k11 * k22 - k12 * k12]
    roots = np.roots(coefficients)
    roots = np.real(roots[np.abs(np.imag(roots)) < 1e-9 * np.max(np.abs(roots))])
    forward = np.sort(roots[roots > 0.0])
    backward = np.sort(-roots[roots < 0.0])
    return forward / (2.0 * np.pi), backward / (2.0 * np.pi)


def disk_inertias(outer_diameter: float, bore: float, thickness: float, density: float) -> tuple[float, float, float]:
    """Mass [kg], polar and diametral inertia [kg m^2] (about its centre) of a thin-walled annular disk.

    ``m = rho pi (D^2 - d^2) t / 4``, ``J_p = m (D^2 + d^2) / 8``, ``J_d = J_p / 2 + m t^2 / 12``
    (hollow cylinder about its axis and about a diameter through its centre).

    Examples
    --------
    >>> m, jp, jd = disk_inertias(0.2, 0.0, 0.02, 1000 / np.pi)
    >>> round(m, 6), round(jp, 9), round(jd, 9)   # m = 1000 * 0.04 * 0.02 / 4 = 0.2 kg
    (0.2, 0.001, 0.000506667)
    """
    m = density * np.pi * (outer_diameter**2 - bore**2) * thickness / 4.0
    jp = m * (outer_diameter**2 + bore**2) / 8.0
    jd = 0.5 * jp + m * thickness**2 / 12.0
    return float(m), float(jp), float(jd)
