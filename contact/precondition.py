"""Two-grid preconditioner of the EHL Newton matrix (used on fine grids).

The Newton matrix of :mod:`contact.reynolds` is

    A = D (B_p + B_h K)      (active rows replaced by identity rows; bordered by
                              the h0 column and the load row in load mode)

with B_p, B_h five-diagonal (the local derivatives of the Reynolds residual
with respect to the pressure and to the film) and K the dense Toeplitz
influence matrix.  The high-frequency part of K is local (its near-diagonal
band), the smooth far field acts on the low frequencies only.  The
preconditioner is one two-grid cycle:

1. smoothing with the banded matrix S = D (B_p + B_h K_band) (K truncated to
   ``KERNEL_BAND`` off-diagonals; factorised with LAPACK gbtrf, O(N));
2. a Galerkin coarse-grid correction P (R A P)^-1 R with linear interpolation P
   and R = P^T on a grid of about N/4 nodes; R A P is assembled in O(N N_c)
   from the fixed product K P (computed once per grid) and factorised densely;
3. smoothing again.

It is rebuilt for every Newton matrix (no stale factors), costs
O(N N_c + N_c^3) to build and O(N log N + N_c^2) to apply, and keeps the GMRES
iteration count nearly independent of N.

References
----------
Venner, C.H., Lubrecht, A.A. (2000) Multilevel Methods in Lubrication. Elsevier, ch. 3 and 7.
Saad, Y. (2003) Iterative Methods for Sparse Linear Systems, 2nd ed. SIAM, ch. 13.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse
from scipy.linalg import lapack

from .ehl_kernels import arnoldi_step, gmres_combination

__all__ = ["COARSENING", "KERNEL_BAND", "MIN_COARSE_NODES", "PRE_SMOOTHING", "GridTransfer", "TwoGridPreconditioner",
           "Workspace", "gmres"]

#: Off-diagonals of the influence matrix kept in the smoother.
KERNEL_BAND = 0
#: Coarse grid size: about N / COARSENING nodes (at least MIN_COARSE_NODES).
COARSENING = 8
MIN_COARSE_NODES = 33
#: Smooth before the coarse correction too (V(1,1) instead of V(0,1)).
PRE_SMOOTHING = True
#: GMRES allocates its Krylov vectors in blocks of this many (doubling).
KRYLOV_BLOCK = 8


class GridTransfer:
    """Linear interpolation between a uniform fine grid and a coarse one, with K P precomputed.

    Parameters
    ----------
    fine_nodes : int
        N.
    kernel_dense : ndarray
        The N x N influence matrix K (scaled units).
    """

    def __init__(self, fine_nodes: int, kernel_dense: np.ndarray):
        n = int(fine_nodes)
        nc = max(MIN_COARSE_NODES, (n - 1) // COARSENING + 1)
        t = np.linspace(0.0, nc - 1.0, n)
        left = np.minimum(np.floor(t).astype(int), nc - 2)
        weight = t - left
        rows = np.repeat(np.arange(n), 2)
        cols = np.column_stack([left, left + 1]).ravel()
        data = np.column_stack([1.0 - weight, weight]).ravel()
        self.fine_nodes = n
        self.coarse_nodes = nc
        self.prolongation = sparse.csr_matrix((data, (rows, cols)), shape=(n, nc))
        self.restriction = self.prolongation.T.tocsr()
        # K P = (P^T K)^T, K symmetric: one sparse-dense product per grid.
        self.kernel_prolongation = np.ascontiguousarray((self.restriction @ kernel_dense).T)
        # CSR pattern of a five-diagonal matrix, filled from row-indexed bands.
        band_rows, band_offsets = [], []
        for i in range(n):
            for o in range(-2, 3):
                if 0 <= i + o < n:
                    band_rows.append(i)
                    band_offsets.append(o)
        band_rows = np.array(band_rows)
        band_offsets = np.array(band_offsets)
        self._band_indices = band_rows + band_offsets
        self._band_gather = (band_offsets + 2) * n + band_rows
        self._band_indptr = np.concatenate([[0], np.cumsum(np.bincount(band_rows, minlength=n))])

    def band_matrix(self, bands: np.ndarray) -> sparse.csr_matrix:
        """CSR matrix of row-indexed bands (bands[o+2, i] = M[i, i+o])."""
        n = self.fine_nodes
        data = bands.ravel()[self._band_gather]
        return sparse.csr_matrix((data, self._band_indices, self._band_indptr), shape=(n, n))


class TwoGridPreconditioner:
    """One two-grid cycle for a given Newton matrix (see the module docstring).

    Parameters
    ----------
    matrix : contact.newton._NewtonMatrix
        The current Newton matrix (operator, scaled bands, border).
    transfer : GridTransfer
        Grid transfer of the matrix's system.
    kernel_column : ndarray
        First column of K (scaled).
    """

    def __init__(self, matrix, transfer: GridTransfer, kernel_column: np.ndarray):
        self.matrix = matrix
        self.transfer = transfer
        n = matrix.n
        self.n = n
        bands_p = matrix._bands_p
        bands_h = matrix._bands_h
        half = 2 + KERNEL_BAND
        self.half = half
        # Smoother S in LAPACK band storage: S[i, j] at ab[kl + ku + i - j, j], kl = ku = half.
        ab = np.zeros((3 * half + 1, n))

        def add(offset, values):
            lo, hi = max(0, -offset), min(n, n - offset)
            ab[2 * half - offset, lo + offset:hi + offset] += values[lo:hi]

        for o in range(-2, 3):
            add(o, bands_p[o + 2])
            for m in range(-KERNEL_BAND, KERNEL_BAND + 1):
                add(o + m, bands_h[o + 2] * kernel_column[abs(m)])
        factors, pivots, info = lapack.dgbtrf(ab, half, half)
        if info != 0:
            raise np.linalg.LinAlgError(f"singular smoother (dgbtrf info {info})")
        self._smoother = (factors, pivots)
        # Galerkin coarse matrix R A P (bordered in load mode).
        P = transfer.prolongation
        R = transfer.restriction
        AP = (transfer.band_matrix(bands_p) @ P).toarray()
        AP += transfer.band_matrix(bands_h) @ transfer.kernel_prolongation
        coarse = R @ AP
        nc = transfer.coarse_nodes
        if matrix.load_mode:
            bordered = np.empty((nc + 1, nc + 1))
            bordered[:nc, :nc] = coarse
            bordered[:nc, nc] = R @ matrix._column_scaled
            bordered[nc, :nc] = (P.T @ matrix.load_row) / matrix.load_scale
            bordered[nc, nc] = matrix.load_corner / matrix.load_scale
            coarse = bordered
        lu, piv, info = lapack.dgetrf(coarse)
        if info != 0:
            raise np.linalg.LinAlgError(f"singular coarse matrix (dgetrf info {info})")
        self._coarse = (lu, piv)

    def _smooth(self, r: np.ndarray) -> np.ndarray:
        factors, pivots = self._smoother
        x, info = lapack.dgbtrs(factors, self.half, self.half, r, pivots)
        return x

    def __call__(self, r: np.ndarray) -> np.ndarray:
        n = self.n
        matrix = self.matrix
        transfer = self.transfer
        if PRE_SMOOTHING:
            x = np.zeros_like(r)
            x[:n] = self._smooth(r[:n])
            residual = r - matrix.matvec(x)
        else:
            x = np.zeros_like(r)
            residual = r
        coarse_rhs = transfer.restriction @ residual[:n]
        if matrix.load_mode:
            coarse_rhs = np.append(coarse_rhs, residual[n])
        lu, piv = self._coarse
        correction, _ = lapack.dgetrs(lu, piv, coarse_rhs)
        x[:n] += transfer.prolongation @ correction[: transfer.coarse_nodes]
        if matrix.load_mode:
            x[n] += correction[-1]
        residual = r - matrix.matvec(x)
        x[:n] += self._smooth(residual[:n])
        return x


class Workspace:
    """Reusable factorisation of a recent Newton matrix (the preconditioner).

    The transient solver keeps one per contact so that consecutive time steps
    reuse the LU factors: a Newton system is solved by GMRES preconditioned
    with the stored factors, and the factors are refreshed (one dense LU) only
    when GMRES does not converge in ``max_krylov`` iterations or needed more
    than ``refresh_after`` iterations in the previous solve.  A refresh builds the
    matrix and its factors in the workspace's kept buffer (:meth:`buffer`).
    ``sensitivity`` keeps the last load-stiffness sensitivity as the start of the
    next one.

    Attributes
    ----------
    factorisations : int
        Dense LU factorisations done so far.
    krylov_iterations : int
        GMRES iterations done so far.
    """

    def __init__(self, max_krylov: int | None = None, krylov_tolerance: float = 1e-3,
                 refresh_after: int | None = None):
        self.lu = None
        self.size = None
        self.stale = False
        self.scale = None
        self.active = None
        self._max_krylov = max_krylov
        self._refresh_after = refresh_after
        self.krylov_tolerance = float(krylov_tolerance)
        self.factorisations = 0
        self.krylov_iterations = 0
        self.two_grid = True
        self.cycle = None
        self.cycle_stale = False
        self.cycles_built = 0
        self.sensitivity = None  # last load-stiffness sensitivity solution per unit load scale (a warm start)
        self._buffer = None  # the dense Newton matrix and then its factors, of the last size

    def refresh_after(self, size: int) -> int:
        """GMRES iterations above which the factors are refreshed for the next solve.

        Cost model (deterministic, so runs are reproducible): a dense LU costs
        ~7.5e-11 N^3 s and one preconditioned GMRES iteration ~4e-5 + 4e-10 N^2 s;
        refresh once a solve spends a fifth of an LU in GMRES iterations.
        """
        if self._refresh_after is not None:
            return self._refresh_after
        lu_cost = 7.5e-11 * size**3
        iteration_cost = 4e-5 + 4e-10 * size**2
        return max(4, int(round(0.2 * lu_cost / iteration_cost)))

    def max_krylov(self, size: int) -> int:
        """GMRES iteration limit before a dense refactorisation."""
        if self._max_krylov is not None:
            return self._max_krylov
        return max(30, 2 * self.refresh_after(size))

    def buffer(self, size: int) -> np.ndarray:
        """Scratch (size x size) C-ordered array of a refresh, kept between refreshes: the dense Newton matrix
        is built in it and its LU factors stored in it (so a refresh overwrites the factors it replaces; a
        fresh array of this size costs its page faults, more than the LU at N ~ 300)."""
        if self._buffer is None or self._buffer.shape[0] != size:
            self._buffer = np.empty((size, size))
        return self._buffer

    def reset(self):
        """Forget the stored factors."""
        self.lu = None
        self.size = None
        self.cycle = None
        self.sensitivity = None

    def copy(self) -> Workspace:
        """A copy with its own factors (the same values), sharing the two-grid cycle."""
        other = Workspace(self._max_krylov, self.krylov_tolerance, self._refresh_after)
        # the copy gets its own factors (a refresh of either overwrites its buffer in place)
        lu = None if self.lu is None else (self.lu[0].copy(order="F"), self.lu[1])  # F: LAPACK's layout
        other.lu, other.size, other.stale = lu, self.size, self.stale
        other.scale, other.active = self.scale, self.active
        other.cycle, other.cycle_stale = self.cycle, self.cycle_stale
        other.sensitivity = self.sensitivity
        other.factorisations, other.krylov_iterations = self.factorisations, self.krylov_iterations
        return other


def gmres(matvec, precondition, rhs: np.ndarray, tolerance: float, max_iterations: int):
    """Right-preconditioned GMRES from x = 0 (classical Gram-Schmidt, a second pass where the first cancels more
    than 30 % of the vector (the "twice is enough" rule of Kahan and Parlett), Givens rotations).

    A Krylov vector that overflows (a diverging preconditioned iteration, as with a stale factor of a much
    changed Newton matrix) ends the iteration unconverged, without a floating-point warning; the callers
    check ``converged`` and the finiteness of x and solve directly instead.

    Returns
    -------
    x : ndarray
        Approximate solution.
    converged : bool
        ||rhs - A x|| <= tolerance ||rhs|| (estimated by the rotated residual).
    iterations : int
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return _gmres(matvec, precondition, rhs, tolerance, max_iterations)


def _gmres(matvec, precondition, rhs, tolerance, max_iterations):
    n = rhs.size
    size = float(np.abs(rhs).max()) if n else 0.0
    if size == 0.0:
        return np.zeros(n), True, 0
    if not math.isfinite(size):
        raise np.linalg.LinAlgError("non-finite right-hand side")
    m = max_iterations
    # Krylov vectors in blocks of KRYLOV_BLOCK (most solves need a few; small arrays come from the heap,
    # large fresh ones from new pages, which cost more than the iterations at N ~ 1000)
    capacity = min(m, KRYLOV_BLOCK)
    basis = np.empty((capacity + 1, n))
    directions = np.empty((capacity, n))
    np.multiply(rhs, 1.0 / size, out=basis[0])  # solve for x / size (no overflow in the norms)
    beta = math.sqrt(float(basis[0] @ basis[0]))
    basis[0] *= 1.0 / beta
    r = np.zeros((m, m))  # the rotated Hessenberg factor (small)
    cs = np.zeros(m)
    sn = np.zeros(m)
    g = np.zeros(m + 1)
    g[0] = beta
    target = tolerance * beta
    converged = False
    j = 0
    for j in range(m):
        if j == capacity:
            capacity = min(m, 2 * capacity)
            basis = np.concatenate([basis, np.empty((capacity + 1 - basis.shape[0], n))])
            directions = np.concatenate([directions, np.empty((capacity - directions.shape[0], n))])
        z = directions[j] = precondition(basis[j])
        w = matvec(z)
        status = arnoldi_step(basis, j, w, r, cs, sn, g, target, beta)
        if status < 0:
            return np.zeros(n), False, j + 1
        if status > 0:
            converged = True
            break
    k = j + 1
    x = np.empty(n)
    if not gmres_combination(r, g, directions, k, size, x):
        raise np.linalg.LinAlgError("singular GMRES Hessenberg factor")
    return x, converged, k
