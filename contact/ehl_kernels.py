"""Compiled kernels of the EHL solver: the nodal laws, the Reynolds residual and its Jacobian bands, the Newton
scaling and matrix-free product, and the Arnoldi step of GMRES (compiled with :func:`contact.jit.jit`).

The residual, its Jacobian and the Newton and GMRES steps live only here. The nodal laws restate the scalar laws of
:mod:`contact.rheology` (Roelands or Barus viscosity, Dowson-Higginson density) in the solver's scaled variables,
where the post-processing of a solution uses the scalar form; the solver's validation tests (Moes, Hertz, squeeze)
and the Jacobian-against-differences tests check them. :class:`contact.reynolds.ReynoldsSystem`,
:mod:`contact.newton` and :func:`contact.precondition.gmres` call them (the discretisation is described in
:mod:`contact.reynolds`). A Newton pass of a transient step at N ~ 300 is then a handful of calls instead of about
fifty small numpy operations, whose call overhead dominated it.

Conventions: "bands" are row-indexed five-diagonal arrays ``bands[k, i] = M[i, i + k - 2]`` (shape (5, N));
a value outside the grid contributes zero.  Optional arrays (the average flow model's factors, a history) are
passed as size-0 arrays when absent.  The arithmetic follows the numpy expressions the kernels replace
(same operations, same order where a sum is written out), IEEE and without fast-math.
"""

from __future__ import annotations

import math

import numpy as np

from .jit import jit

__all__ = ["DFLOW_FILM", "DINV_ETA", "DMASS_FILM", "DPHI", "DRHO", "DSHEAR", "FLOW_FILM", "INV_ETA", "MASS_FILM",
           "PHI", "RHO", "SHEAR", "VISCOSITY_BARUS", "VISCOSITY_ISO", "VISCOSITY_ROELANDS", "arnoldi_step",
           "band_product", "banded_times_dense", "gmres_combination", "jacobian_bands", "merit", "newton_bands",
           "newton_scaling", "nodal_properties", "reynolds_residual", "scaling_ratio"]

#: Viscosity law codes of :func:`nodal_properties`.
VISCOSITY_ISO, VISCOSITY_BARUS, VISCOSITY_ROELANDS = 0, 1, 2


#: Rows of the nodal array of :func:`nodal_properties`.
RHO, DRHO, INV_ETA, DINV_ETA, FLOW_FILM, DFLOW_FILM = 0, 1, 2, 3, 4, 5
#: Rows of the average flow model's array (:class:`contact.reynolds._AverageFlow`): phi_x, d phi_x/dH, the mass
#: film H_q, dH_q/dH, the shear-flow film s and ds/dH.
PHI, DPHI, MASS_FILM, DMASS_FILM, SHEAR, DSHEAR = 0, 1, 2, 3, 4, 5


@jit
def nodal_properties(P, H, law, sigma, sharpness, out):
    """Nodal density, inverse viscosity and flow film with their derivatives into the rows of ``out`` (6, N)
    (RHO, DRHO, INV_ETA, DINV_ETA, FLOW_FILM, DFLOW_FILM).

    ``law`` = (p_ref, code, alpha, ln(eta0/eta_inf), z, c, compressible, A, B): rho_bar = 1 + A p / (1 + B p)
    (Dowson-Higginson, if compressible) and d/dP; 1/eta_bar by the law ``code`` (Roelands: exp(-ln_ratio
    ((1 + c p)^z - 1)); Barus: exp(-alpha p); isoviscous: 1) and d/dP, through ln(eta) so that 1/eta
    underflows to 0; the flow film h_f and dh_f/dH: max(H, 0) for smooth surfaces (``sigma`` <= 0),
    sigma ln(1 + exp(k H / sigma)) / k otherwise (physics.md section 4).
    """
    n = P.size
    p_ref, code, alpha, ln_ratio, z, c = law[0], law[1], law[2], law[3], law[4], law[5]
    compressible, dh_a, dh_b = law[6] != 0.0, law[7], law[8]
    for i in range(n):
        p = P[i] * p_ref
        if code == VISCOSITY_ROELANDS:
            base = 1.0 + c * p
            power = base**z
            ie = math.exp(-ln_ratio * (power - 1.0))
            dln = ln_ratio * z * c * power / base * p_ref
        elif code == VISCOSITY_BARUS:
            ie = math.exp(-alpha * p)
            dln = alpha * p_ref
        else:
            ie = 1.0
            dln = 0.0
        out[INV_ETA, i] = ie
        out[DINV_ETA, i] = -dln * ie
        if compressible:
            den = 1.0 / (1.0 + dh_b * p)
            out[RHO, i] = 1.0 + dh_a * p * den
            out[DRHO, i] = dh_a * den * den * p_ref
        else:
            out[RHO, i] = 1.0
            out[DRHO, i] = 0.0
        h = H[i]
        if sigma <= 0.0:
            if h > 0.0:
                out[FLOW_FILM, i] = h
                out[DFLOW_FILM, i] = 1.0
            elif h <= 0.0:
                out[FLOW_FILM, i] = 0.0
                out[DFLOW_FILM, i] = 0.0
            else:  # nan stays visible
                out[FLOW_FILM, i] = h
                out[DFLOW_FILM, i] = 0.0
        else:
            t = sharpness * h / sigma
            # ln(1 + e^t) without overflow, as numpy's logaddexp(0, t)
            if t > 0.0:
                soft = t + math.log1p(math.exp(-t))
            elif t <= 0.0:
                soft = math.log1p(math.exp(t))
            else:
                soft = t
            out[FLOW_FILM, i] = sigma * soft / sharpness
            out[DFLOW_FILM, i] = 0.5 * (1.0 + math.tanh(0.5 * t))


@jit
def reynolds_residual(P, nodal, flow, couette, shear_bands, coefficients, history, residual, eps_q):
    """Residual of the discrete Reynolds equation (contact.reynolds) into ``residual``; eps and the mass film
    q into the rows of ``eps_q`` (2, N).

    ``nodal``: the rows of :func:`nodal_properties`; ``flow``: the average flow model's rows (PHI, ...) or an
    empty array; ``coefficients`` = (kappa_u, kappa_s, time coefficient, 1/dX^2); ``history`` or an empty array.
    eps = rho_bar h_f^3 / eta_bar (times phi_x), q = rho_bar h_f (rho_bar H_q with the flow model);
    R_i = (eps_{i+1/2} (P_{i+1} - P_i) - eps_{i-1/2} (P_i - P_{i-1})) / dX^2 - kappa_u (C q)_i
    - kappa_s (C_s rho_bar s)_i - time_coefficient q_i - history_i, a face eps the mean of its nodes, C the
    upwind bands ``couette`` (C_s ``shear_bands`` for the shear flow); boundary rows P.
    """
    n = P.size
    kappa_u, kappa_s, time_coefficient, inv_dx2 = coefficients[0], coefficients[1], coefficients[2], coefficients[3]
    with_flow = flow.shape[0] > 0
    with_shear = with_flow and kappa_s != 0.0
    with_history = history.size > 0
    eps = eps_q[0]
    q = eps_q[1]
    for i in range(n):
        hc = nodal[FLOW_FILM, i]
        rho = nodal[RHO, i]
        e = rho * nodal[INV_ETA, i] * (hc * hc) * hc
        if with_flow:
            e = e * flow[PHI, i]
            q[i] = rho * flow[MASS_FILM, i]
        else:
            q[i] = rho * hc
        eps[i] = e
    for i in range(1, n - 1):
        left = (eps[i - 1] + eps[i]) * 0.5 * (P[i] - P[i - 1])
        right = (eps[i] + eps[i + 1]) * 0.5 * (P[i + 1] - P[i])
        value = (right - left) * inv_dx2
        transport = 0.0
        for k in range(5):
            j = i + k - 2
            if 0 <= j < n:
                transport += couette[k, i] * q[j]
        value -= transport * kappa_u
        if with_shear:
            transport = 0.0
            for k in range(5):
                j = i + k - 2
                if 0 <= j < n:
                    transport += shear_bands[k, i] * (nodal[RHO, j] * flow[SHEAR, j])
            value -= kappa_s * transport
        if time_coefficient != 0.0:
            value -= time_coefficient * q[i]
            if with_history:
                value -= history[i]
        residual[i] = value
    residual[0] = P[0]
    residual[n - 1] = P[n - 1]


@jit
def jacobian_bands(P, nodal, eps_q, flow, couette, shear_bands, coefficients, jac):
    """Row-indexed bands of dR/dP (local) and dR/dH into ``jac[0]`` and ``jac[1]`` (2, 5, N) (boundary rows of
    P: identity), by the chain rule through eps(P, H) and q(P, H) of :func:`reynolds_residual` (same arguments)."""
    n = P.size
    kappa_u, kappa_s, time_coefficient, inv_dx2 = coefficients[0], coefficients[1], coefficients[2], coefficients[3]
    with_flow = flow.shape[0] > 0
    with_shear = with_flow and kappa_s != 0.0
    eps = eps_q[0]
    half = 0.5 * inv_dx2
    for k in range(5):
        for m in range(2):
            jac[m, k, 0] = 0.0
            jac[m, k, n - 1] = 0.0
    jac[0, 2, 0] = 1.0
    jac[0, 2, n - 1] = 1.0
    for i in range(1, n - 1):
        left = P[i] - P[i - 1]
        right = P[i + 1] - P[i]
        d1 = -left * half
        d2 = (right - left) * half
        d3 = right * half
        for k in range(5):
            j = i + k - 2
            if j < 0 or j >= n:
                jac[0, k, i] = 0.0
                jac[1, k, i] = 0.0
                continue
            hc = nodal[FLOW_FILM, j]
            dhc = nodal[DFLOW_FILM, j]
            rho = nodal[RHO, j]
            drho = nodal[DRHO, j]
            h2 = hc * hc
            deps_dp = h2 * hc * (drho * nodal[INV_ETA, j] + rho * nodal[DINV_ETA, j])
            if with_flow:
                deps_dh = rho * nodal[INV_ETA, j] * h2 * (3.0 * flow[PHI, j] * dhc + hc * flow[DPHI, j])
                deps_dp = deps_dp * flow[PHI, j]
                dq_dp = drho * flow[MASS_FILM, j]
                dq_dh = rho * flow[DMASS_FILM, j]
            else:
                deps_dh = 3.0 * (rho * nodal[INV_ETA, j]) * h2 * dhc
                dq_dp = drho * hc
                dq_dh = rho * dhc
            d_eps = d1 if k == 1 else (d2 if k == 2 else (d3 if k == 3 else 0.0))
            d_q = -kappa_u * couette[k, i]
            if k == 2:
                d_q -= time_coefficient
            value_p = d_eps * deps_dp + d_q * dq_dp
            value_h = d_eps * deps_dh + d_q * dq_dh
            if with_shear:
                d_s = -kappa_s * shear_bands[k, i]
                value_p += d_s * (drho * flow[SHEAR, j])
                value_h += d_s * (rho * flow[DSHEAR, j])
            jac[0, k, i] = value_p
            jac[1, k, i] = value_h
        face_left = (eps[i - 1] + eps[i]) * 0.5
        face_right = (eps[i] + eps[i + 1]) * 0.5
        jac[0, 1, i] += face_left * inv_dx2
        jac[0, 2, i] -= (face_left + face_right) * inv_dx2
        jac[0, 3, i] += face_right * inv_dx2


@jit
def newton_scaling(jac_p, jac_h, k0, k1, k2, residual, P, interior, scale_c, active, rhs):
    """Row scaling c_i = 1/|J_ii| (J = dR/dP with the elastic part, K's first column k0, k1, k2; bounded to
    1e12 times the smallest) into ``scale_c``, the active set ~interior | (P <= -c R) into ``active`` and the
    Newton right-hand side (-c R, -P on the active rows) into ``rhs[:N]``.

    Returns (max |phi|, sum phi^2) of phi = min(P, -c R) (boundary rows P), nan if phi is not finite.
    """
    n = P.size
    largest = 0.0
    for i in range(n):
        d = jac_p[2, i] + jac_h[2, i] * k0
        if i >= 1:
            d += jac_h[1, i] * k1
        if i <= n - 2:
            d += jac_h[3, i] * k1
        if i >= 2:
            d += jac_h[0, i] * k2
        if i <= n - 3:
            d += jac_h[4, i] * k2
        d = abs(d)
        scale_c[i] = d
        if d > largest or d != d:
            largest = d
    floor = 1e-12 * max(largest, 1e-300)
    for i in range(n):
        d = scale_c[i]
        scale_c[i] = 1.0 / (floor if d < floor else d)  # nan stays nan, as numpy's maximum
        target = -scale_c[i] * residual[i]
        active[i] = (not interior[i]) or P[i] <= target
        rhs[i] = -P[i] if active[i] else target
    return merit(P, residual, scale_c)


@jit
def scaling_ratio(scale_old, active_old, scale_new, active_new, out):
    """out_i = c_old,i / c_new,i on the rows active in neither, 1 elsewhere (and on a bordered last entry): the
    factors of an older Newton matrix under the current row scaling."""
    n = scale_new.size
    for i in range(out.size):
        out[i] = 1.0
    for i in range(n):
        if not (active_new[i] or active_old[i]):
            out[i] = scale_old[i] / scale_new[i]


@jit
def merit(P, residual, scale_c):
    """(max |phi|, sum phi^2) of phi = min(P, -c R) with phi = P on the boundary rows; nan if phi or the
    residual is not finite."""
    n = P.size
    worst = 0.0
    total = 0.0
    for i in range(n):
        if not math.isfinite(residual[i]):
            return math.nan, math.nan
        if i == 0 or i == n - 1:
            value = P[i]
        else:
            other = -scale_c[i] * residual[i]
            if P[i] < other:
                value = P[i]
            elif other <= P[i]:
                value = other
            else:  # nan, as numpy's minimum
                value = math.nan
        if not math.isfinite(value):
            return math.nan, math.nan
        a = abs(value)
        if a > worst:
            worst = a
        total += value * value
    return worst, total


@jit
def newton_bands(jac_p, jac_h, scale_c, active, bands, column_scaled):
    """Scaled Newton bands D B_p, D B_h into ``bands`` (2, 5, N) with the active rows made identity rows, and
    the scaled h0 column D dR/dH0 (zero on the active and the boundary rows) into ``column_scaled``.

    Returns nothing; dR/dH0 = sum over the bands of dR/dH (a uniform shift of H).
    """
    n = scale_c.size
    for i in range(n):
        c = scale_c[i]
        if active[i]:
            for k in range(5):
                bands[0, k, i] = 0.0
                bands[1, k, i] = 0.0
            bands[0, 2, i] = 1.0
            column_scaled[i] = 0.0
            continue
        column = 0.0
        for k in range(5):
            bands[0, k, i] = jac_p[k, i] * c
            bands[1, k, i] = jac_h[k, i] * c
            column += jac_h[k, i]
        column_scaled[i] = 0.0 if (i == 0 or i == n - 1) else column * c


@jit
def band_product(bands, v, kv, column_scaled, load_row, load_corner, load_scale, out):
    """out = B_p v + B_h (K v) (``bands`` (2, 5, N), ``kv`` = K v, or B_p v alone when kv is size 0); bordered
    when ``out`` has N + 1 entries: + column v_N on the rows and the load row (load_row . v + corner v_N) / scale.
    """
    n = bands.shape[2]
    elastic = kv.size > 0
    for i in range(n):
        total = 0.0
        for k in range(5):
            j = i + k - 2
            if 0 <= j < n:
                total += bands[0, k, i] * v[j]
                if elastic:
                    total += bands[1, k, i] * kv[j]
        out[i] = total
    if out.size > n:
        last = v[n]
        row = 0.0
        for i in range(n):
            out[i] += column_scaled[i] * last
            row += load_row[i] * v[i]
        out[n] = (row + load_corner * last) / load_scale


@jit
def arnoldi_step(basis, j, w, r, cs, sn, g, target, beta):
    """One Arnoldi step of GMRES: orthogonalise ``w`` = A z_j against ``basis[:j+1]`` (classical Gram-Schmidt, a
    second pass where the first cancels more than 30 % of the vector), rotate the new Hessenberg column by the
    previous Givens rotations and a new one (``cs``, ``sn``; column j of ``r``; the rotated right-hand side
    ``g``), and store w / |w| as ``basis[j+1]``.

    Returns 1 when the rotated residual |g_{j+1}| <= target (or w vanished: an invariant subspace), 0 to go on,
    -1 on a breakdown (a zero or non-finite rotation).  The products are BLAS calls (np.dot).
    """
    block = basis[: j + 1]
    norm_before = math.sqrt(np.dot(w, w))
    h = np.dot(block, w)
    w -= np.dot(h, block)
    norm_w = math.sqrt(np.dot(w, w))
    if norm_w < 0.7 * norm_before:  # cancellation: orthogonalise once more (classical Gram-Schmidt twice)
        h2 = np.dot(block, w)
        w -= np.dot(h2, block)
        h += h2
        norm_w = math.sqrt(np.dot(w, w))
    for i in range(j):  # previous Givens rotations
        c, s_ = cs[i], sn[i]
        x0, x1 = h[i], h[i + 1]
        h[i] = c * x0 + s_ * x1
        h[i + 1] = c * x1 - s_ * x0
    x0, x1 = h[j], norm_w
    radius = math.hypot(x0, x1)
    if radius == 0.0 or not math.isfinite(radius):
        return -1
    c, s_ = x0 / radius, x1 / radius
    cs[j] = c
    sn[j] = s_
    h[j] = radius
    g[j + 1] = -s_ * g[j]
    g[j] = c * g[j]
    for i in range(j + 1):
        r[i, j] = h[i]
    if abs(g[j + 1]) <= target or norm_w <= 1e-14 * beta:
        return 1
    basis[j + 1] = w * (1.0 / norm_w)
    return 0


@jit
def gmres_combination(r, g, directions, k, size, out):
    """x = size sum_i y_i z_i with R y = g (the k x k upper triangle of ``r``, back substitution) into ``out``.

    Returns False if R has a zero diagonal entry (x is then not formed).
    """
    y = np.zeros(k)
    for i in range(k - 1, -1, -1):
        s = g[i]
        for m in range(i + 1, k):
            s -= r[i, m] * y[m]
        if r[i, i] == 0.0:
            return False
        y[i] = s / r[i, i]
    out[:] = size * np.dot(y, directions[:k])
    return True



@jit
def banded_times_dense(bands, K, out):
    """out = B K for row-indexed five-diagonal bands B (5, N) and a dense (N, N) K: row i is
    sum_k B[i, i + k - 2] K[i + k - 2, :] (rows beyond the grid contribute nothing)."""
    n = bands.shape[1]
    for i in range(2, n - 2):
        b0, b1, b2, b3, b4 = bands[0, i], bands[1, i], bands[2, i], bands[3, i], bands[4, i]
        r0, r1, r2, r3, r4 = K[i - 2], K[i - 1], K[i], K[i + 1], K[i + 2]
        row = out[i]
        for t in range(n):
            row[t] = (((b0 * r0[t] + b1 * r1[t]) + b2 * r2[t]) + b3 * r3[t]) + b4 * r4[t]
    for i in range(n):
        if 2 <= i < n - 2:
            continue
        for t in range(n):
            total = 0.0
            for k in range(5):
                j = i + k - 2
                if 0 <= j < n:
                    total += bands[k, i] * K[j, t]
            out[i, t] = total
