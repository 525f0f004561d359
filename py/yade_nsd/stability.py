# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""Exact stability limit of YADE's leapfrog for a linearised scene (independent numpy/scipy reference).

The linearised equations of motion are M x'' = -K x - C x' (M mass, K tangent stiffness, C dashpot
matrix; gravity and other constant forces drop out). YADE's NewtonIntegrator is a leapfrog with the
velocities at half steps, and a contact law sees the velocity stored at force time, v_{n-1/2}:

    v_{n+1/2} = v_{n-1/2} + dt M^-1 (-K x_n - C v_{n-1/2})
    x_{n+1}   = x_n + dt v_{n+1/2}

On the state z_n = (x_n, v_{n-1/2}) this is z_{n+1} = A(dt) z_n with the 2n x 2n matrix

    A = [[I - dt^2 M^-1 K,  dt (I - dt M^-1 C)],
         [   -dt M^-1 K,        I - dt M^-1 C ]]          (leapfrog_matrix)

and the scheme is stable while the spectral radius rho(A) <= 1.

Exact criterion used by critical_dt (derivation, M, K, C symmetric, M > 0, K and C >= 0):
an eigenpair A z = lam z has z = (x, (lam-1)/(lam dt) x) and
    [(lam-1)^2 M + dt^2 lam K + dt (lam-1) C] x = 0.
On the unit circle, lam = e^{i theta}, the imaginary part of x^H[...]x/lam is dt sin(theta) x^H C x,
so an eigenvalue can reach the circle only at lam = +1 (needs K x = 0: rigid modes, neutral for every
dt), at lam = -1, or in an undamped mode (C x = 0), which reaches -1 too. So stability is lost exactly
when lam = -1 becomes an eigenvalue, i.e. when
    Q(dt) = dt^2 K + 2 dt C - 4 M
becomes singular. Q(0) = -4M < 0 and each Rayleigh quotient of Q grows with dt, so

    dt_crit = the root of  lambda_max( M^-1/2 (dt^2 K + 2 dt C) M^-1/2 ) = 4,

a monotone function of dt, bracketed by 4/(g + sqrt(g^2 + 4 w^2)) <= dt_crit <= 2/w
(w^2 = lambda_max(M^-1 K), g = lambda_max(M^-1 C)) and solved with brentq on a symmetric eigenvalue:
no tolerance on rho is needed, and beyond dt_crit a real eigenvalue lam < -1 exists (the quadratic
form above is negative definite as |lam| -> infinity and not at lam = -1).
For one dof (omega, zeta = c/(2 m omega)) this gives dt^2 omega^2 + 4 zeta omega dt - 4 = 0,
    dt_crit = (2/omega) (sqrt(1 + zeta^2) - zeta)               (single_mode_critical_dt)
i.e. docs/physics.md §9 is exact for this scheme (the dashpot seeing v_{n-1/2}). For a chain it is
exact only if C is diagonal in the modes of (K, M); in general the full matrices are needed.

critical_dt_spectral solves rho(A(dt)) = 1 + tol directly on the 2n x 2n matrix (dense, O(n^3) per
evaluation): an independent cross-check of critical_dt for small systems.

scene_matrices / scene_critical_dt read the current YADE scene (yade is imported lazily).
"""
import math
from typing import NamedTuple

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg
from scipy.optimize import brentq

DENSE_MAX_DOFS = 2000  # above this, method="auto" uses sparse matrices and ARPACK


class Matrices(NamedTuple):
    """Mass, stiffness and damping matrices of a linearised system (dense arrays or scipy.sparse)."""
    M: object
    K: object
    C: object


class SceneMatrices(NamedTuple):
    """Matrices of a YADE scene; dofs[i] = (body id, component) of row i, component in x y z rx ry rz."""
    M: object
    K: object
    C: object
    dofs: list


# ---------------------------------------------------------------------------------------------------
# single mode (closed forms)

def single_mode_critical_dt(omega, zeta=0.0):
    """Exact stable-step limit of YADE's leapfrog for one mode x'' = -omega^2 x - 2 zeta omega x'.

    (2/omega)(sqrt(1+zeta^2) - zeta), with the dashpot evaluated at v_{n-1/2} (see the module
    docstring; Jury conditions on the 2x2 amplification matrix give the same). Written as
    2/(omega (sqrt(1+zeta^2) + zeta)) to avoid cancellation at large zeta. omega = 0 gives inf."""
    omega, zeta = float(omega), float(zeta)
    if omega < 0 or zeta < 0:
        raise ValueError(f"omega and zeta must be >= 0, got omega={omega}, zeta={zeta}")
    if omega == 0:
        return math.inf
    return 2.0 / (omega * (math.sqrt(1.0 + zeta * zeta) + zeta))


def single_mode_matrix(omega, zeta, dt):
    """2x2 leapfrog matrix of one mode on the state (x_n, v_{n-1/2}) (dashpot sees v_{n-1/2})."""
    a = omega * dt
    damp = 1.0 - 2.0 * zeta * a
    return np.array([[1.0 - a * a, dt * damp], [-omega * omega * dt, damp]])


def leapfrog_amplification(omega, zeta, dt):
    """Spectral radius of single_mode_matrix(omega, zeta, dt) (numpy-vectorised over the arguments).

    Characteristic polynomial lam^2 - T lam + D with T = 2 - a^2 - 2 zeta a, D = 1 - 2 zeta a,
    a = omega dt."""
    a = np.asarray(omega, dtype=float) * np.asarray(dt, dtype=float)
    z = np.asarray(zeta, dtype=float)
    T = 2.0 - a * a - 2.0 * z * a
    D = 1.0 - 2.0 * z * a
    s = np.sqrt((T * T - 4.0 * D).astype(complex))
    rho = np.maximum(np.abs((T + s) / 2), np.abs((T - s) / 2))
    return rho if rho.ndim else float(rho)


# ---------------------------------------------------------------------------------------------------
# matrices

def _is_sparse(A):
    return scipy.sparse.issparse(A)


def _mass_vector(M):
    """Diagonal of M if M is a vector or a diagonal matrix, else None."""
    if _is_sparse(M):
        M = scipy.sparse.csr_matrix(M)
        d = M.diagonal()
        off = M - scipy.sparse.diags(d)
        off.eliminate_zeros()
        return d if off.nnz == 0 else None
    M = np.asarray(M, dtype=float)
    if M.ndim == 1:
        return M
    d = np.diag(M)
    return d if np.count_nonzero(M - np.diag(d)) == 0 else None


def _unpack(M, K, C):
    if K is None:  # a (M, K, C) triple such as column_matrices() or scene_matrices() returns
        M, K, C = M[0], M[1], M[2]
    return M, K, C


def _scaled(M, K, C, sparse):
    """M^-1/2 K M^-1/2 and M^-1/2 C M^-1/2 (Cholesky L^-1 K L^-T for a full dense M)."""
    n = K.shape[0]
    if C is None:
        C = scipy.sparse.csr_matrix((n, n)) if sparse else np.zeros((n, n))
    for name, A in (("K", K), ("C", C)):
        if A.shape != (n, n):
            raise ValueError(f"{name} must be {n}x{n}, got {A.shape}")
        asym = abs(A - A.T).max() if _is_sparse(A) else np.abs(A - A.T).max()
        if asym > 1e-12 * max(1e-300, abs(A).max()):
            raise ValueError(f"{name} is not symmetric: use critical_dt_spectral for a non-symmetric system")
    m = _mass_vector(M)
    if m is not None:
        if m.shape != (n,):
            raise ValueError(f"M must have {n} dofs, got {m.shape}")
        if not np.all(m > 0):
            raise ValueError("all masses / inertias must be > 0")
        s = 1.0 / np.sqrt(m)
        if sparse:
            S = scipy.sparse.diags(s)
            return (S @ scipy.sparse.csr_matrix(K) @ S).tocsr(), (S @ scipy.sparse.csr_matrix(C) @ S).tocsr()
        K = K.toarray() if _is_sparse(K) else np.asarray(K, dtype=float)
        C = C.toarray() if _is_sparse(C) else np.asarray(C, dtype=float)
        return s[:, None] * K * s[None, :], s[:, None] * C * s[None, :]
    if sparse:
        raise ValueError("the sparse path needs a diagonal (lumped) mass matrix")
    M = M.toarray() if _is_sparse(M) else np.asarray(M, dtype=float)
    L = scipy.linalg.cholesky(M, lower=True)
    K = K.toarray() if _is_sparse(K) else np.asarray(K, dtype=float)
    C = C.toarray() if _is_sparse(C) else np.asarray(C, dtype=float)

    def sym(A):
        X = scipy.linalg.solve_triangular(L, A, lower=True)
        return scipy.linalg.solve_triangular(L, X.T, lower=True)

    return sym(K), sym(C)


def _bandwidth(A):
    i, j = np.nonzero(A)
    return int(np.abs(i - j).max()) if i.size else 0


class _LambdaMax:
    """lambda_max(h^2 Kt + 2 h Ct) for symmetric Kt, Ct: banded LAPACK, dense LAPACK or ARPACK."""

    def __init__(self, Kt, Ct, sparse):
        self.Kt, self.Ct, self.sparse = Kt, Ct, sparse
        self.n = Kt.shape[0]
        self.v0 = None
        self.band = None
        if not sparse:
            b = max(_bandwidth(Kt), _bandwidth(Ct))
            self.band = b if b < self.n // 4 else None  # chains: O(n b^2) instead of O(n^3)

    def __call__(self, h):
        A = h * h * self.Kt + 2.0 * h * self.Ct
        n = self.n
        if self.sparse and n > 20:
            # warm start from the previous eigenvector: brentq's iterates change A only slightly
            v0 = self.v0 if self.v0 is not None else np.random.default_rng(12345).standard_normal(n)
            w, v = scipy.sparse.linalg.eigsh(A, k=1, which="LA", v0=v0, ncv=min(n - 1, 40), tol=1e-14,
                                             maxiter=100 * n)
            self.v0 = v[:, 0]
            return float(w[0])
        if _is_sparse(A):
            A = A.toarray()
        if self.band is not None and n > 1:
            b = self.band
            ab = np.zeros((b + 1, n))
            for k in range(b + 1):  # lower banded storage: ab[k, j] = A[j+k, j]
                ab[k, : n - k] = np.diagonal(A, -k)
            return float(scipy.linalg.eig_banded(ab, lower=True, eigvals_only=True, select="i",
                                                 select_range=(n - 1, n - 1))[0])
        return float(scipy.linalg.eigh(A, eigvals_only=True, subset_by_index=[n - 1, n - 1])[0])


def _choose_sparse(method, n):
    if method == "auto":
        return n > DENSE_MAX_DOFS
    if method not in ("dense", "sparse"):
        raise ValueError(f"method must be 'auto', 'dense' or 'sparse', got {method!r}")
    return method == "sparse"


def undamped_critical_dt(M, K=None, C=None, method="auto"):
    """2/omega_max, omega_max^2 = lambda_max(M^-1 K): the limit without damping (C is ignored)."""
    M, K, _ = _unpack(M, K, C)
    sparse = _choose_sparse(method, K.shape[0])
    Kt, Ct = _scaled(M, K, None, sparse)
    w2 = _LambdaMax(Kt, Ct, sparse)(1.0)
    return math.inf if w2 <= 0 else 2.0 / math.sqrt(w2)


def critical_dt(M, K=None, C=None, method="auto", full_output=False):
    """Largest dt for which YADE's leapfrog of M x'' = -K x - C x' is stable (spectral radius <= 1).

    M: masses (1-D array, diagonal or full SPD matrix), K: symmetric stiffness (>= 0), C: symmetric
    damping (>= 0) or None, all dense numpy or scipy.sparse; or pass one (M, K, C) triple as M
    (e.g. critical_dt(column_matrices(...)) or critical_dt(scene_matrices())).
    method: 'dense' (LAPACK; banded solver for narrow-band matrices such as chains), 'sparse'
    (ARPACK eigsh, needs a diagonal M) or 'auto' (dense up to DENSE_MAX_DOFS dofs).

    Exact: the root of lambda_max(M^-1/2 (dt^2 K + 2 dt C) M^-1/2) = 4 (module docstring), found by
    brentq between the damped lower bound 4/(g + sqrt(g^2 + 4 w^2)) and the undamped bound 2/w.
    Returns inf when nothing is stiff (w = 0). full_output=True returns (dt, info) with info a dict of
    omega_max, gamma_max (= lambda_max(M^-1 C)) and the bracket."""
    M, K, C = _unpack(M, K, C)
    if K.shape[0] == 0:  # no free dof touched by a contact (e.g. an empty scene)
        return (math.inf, {}) if full_output else math.inf
    sparse = _choose_sparse(method, K.shape[0])
    Kt, Ct = _scaled(M, K, C, sparse)
    lam = _LambdaMax(Kt, Ct, sparse)
    w2 = _LambdaMax(Kt, 0 * Ct, sparse)(1.0)
    if w2 <= 0:
        return (math.inf, {}) if full_output else math.inf
    omega = math.sqrt(w2)
    gam = max(0.0, 0.5 * _LambdaMax(0 * Kt, Ct, sparse)(1.0))  # lambda_max(h^2*0 + 2*1*Ct)/2
    hi = 2.0 / omega
    lo = 4.0 / (gam + math.sqrt(gam * gam + 4.0 * w2))

    def f(h):
        return lam(h) - 4.0

    f_hi = f(hi)
    if f_hi <= 0 or gam <= 0:  # the top mode is undamped: the undamped bound is attained (with C = 0 the
        dt = hi                # bracket is empty, lo = hi, and f(hi) may exceed 0 by ARPACK's rounding)
    else:
        f_lo = f(lo)
        if f_lo >= 0:
            dt = lo
        else:
            dt = brentq(f, lo, hi, xtol=1e-16 * hi, rtol=4 * np.finfo(float).eps, maxiter=200)
    if full_output:
        return dt, {"omega_max": omega, "gamma_max": gam, "bracket": (lo, hi), "sparse": sparse}
    return dt


def critical_mode(M, K=None, C=None, method="auto"):
    """(dt_crit, x): critical_dt and the displacement shape x of the mode that goes unstable there.

    x solves (dt^2 K + 2 dt C - 4 M) x = 0 at dt = dt_crit (the leapfrog eigenvalue -1: the mode flips
    sign every step); it is normalised to x^T M x = 1 and to a positive largest component. Exciting
    it (e.g. as a velocity perturbation) is the quickest way to see the instability of a simulation."""
    M, K, C = _unpack(M, K, C)
    dt = critical_dt(M, K, C, method=method)
    if not math.isfinite(dt):
        raise ValueError("no stiffness: there is no critical mode")
    sparse = _choose_sparse(method, K.shape[0])
    Kt, Ct = _scaled(M, K, C, sparse)
    A = dt * dt * Kt + 2.0 * dt * Ct
    if sparse and A.shape[0] > 20:
        _, v = scipy.sparse.linalg.eigsh(A, k=1, which="LA", ncv=min(A.shape[0] - 1, 40), tol=1e-14,
                                         v0=np.random.default_rng(12345).standard_normal(A.shape[0]))
        y = v[:, 0]
    else:
        A = A.toarray() if _is_sparse(A) else A
        n = A.shape[0]
        y = scipy.linalg.eigh(A, subset_by_index=[n - 1, n - 1])[1][:, 0]
    m = _mass_vector(M)
    if m is not None:
        x = y / np.sqrt(m)
    else:  # y = L^T x with M = L L^T
        Md = M.toarray() if _is_sparse(M) else np.asarray(M, dtype=float)
        x = scipy.linalg.solve_triangular(scipy.linalg.cholesky(Md, lower=True).T, y, lower=False)
    x = x / math.sqrt(x @ (m * x) if m is not None else x @ (Md @ x))
    return dt, x * np.sign(x[np.argmax(np.abs(x))])


def leapfrog_matrix(M, K, C, dt):
    """The 2n x 2n update matrix A(dt) on the state (x_n, v_{n-1/2}) (module docstring).

    Sparse (CSR) if K is sparse, else dense. M: masses (vector or diagonal matrix) or a full matrix
    (dense only); C may be None."""
    n = K.shape[0]
    m = _mass_vector(M)
    if _is_sparse(K):
        if m is None:
            raise ValueError("the sparse leapfrog matrix needs a diagonal mass matrix")
        Minv = scipy.sparse.diags(1.0 / m)
        I = scipy.sparse.identity(n, format="csr")
        MK = Minv @ scipy.sparse.csr_matrix(K)
        MC = Minv @ scipy.sparse.csr_matrix(C) if C is not None else scipy.sparse.csr_matrix((n, n))
        D = I - dt * MC
        return scipy.sparse.bmat([[I - dt * dt * MK, dt * D], [-dt * MK, D]], format="csr")
    K = np.asarray(K, dtype=float)
    C = np.zeros((n, n)) if C is None else (C.toarray() if _is_sparse(C) else np.asarray(C, dtype=float))
    if m is not None:
        MK, MC = K / m[:, None], C / m[:, None]
    else:
        Md = M.toarray() if _is_sparse(M) else np.asarray(M, dtype=float)
        MK, MC = np.linalg.solve(Md, K), np.linalg.solve(Md, C)
    I = np.eye(n)
    D = I - dt * MC
    return np.block([[I - dt * dt * MK, dt * D], [-dt * MK, D]])


def spectral_radius(M, K, C, dt):
    """Spectral radius of leapfrog_matrix(M, K, C, dt): dense LAPACK up to DENSE_MAX_DOFS dofs, else ARPACK
    eigs (largest magnitude; slow and less reliable when many eigenvalues sit near the unit circle)."""
    A = leapfrog_matrix(M, K, C, dt)
    if _is_sparse(A) and A.shape[0] > 2 * DENSE_MAX_DOFS:
        w = scipy.sparse.linalg.eigs(A, k=6, which="LM", return_eigenvectors=False, maxiter=100 * A.shape[0])
        return float(np.abs(w).max())
    if _is_sparse(A):
        A = A.toarray()
    return float(np.abs(scipy.linalg.eigvals(A)).max())


def critical_dt_spectral(M, K=None, C=None, tol=1e-7):
    """Cross-check of critical_dt: brentq on spectral_radius(dt) - 1 - tol over the 2n x 2n matrix.

    tol absorbs round-off: without damping rho = 1 on the whole stable range, and near the limit the
    eigenvalues of A coalesce at -1, where LAPACK resolves them only to ~sqrt(machine eps). The result
    exceeds the exact limit by O(tol) (damped, simple crossing) or O(tol^2) (undamped, square-root
    crossing). Dense and O(n^3) per evaluation: for small systems (n up to a few hundred)."""
    M, K, C = _unpack(M, K, C)
    dt0, info = critical_dt(M, K, C, method="dense", full_output=True)
    if not math.isfinite(dt0):
        return dt0
    lo, hi = info["bracket"]
    lo *= 0.5

    def g(h):
        return spectral_radius(M, K, C, h) - 1.0 - tol

    if g(lo) >= 0:
        raise RuntimeError(f"spectral radius already > 1+tol at the lower bound dt={lo:g}")
    hi *= 1.05
    for _ in range(60):
        if g(hi) > 0:
            break
        hi *= 1.2
    else:
        raise RuntimeError("no unstable dt found above the undamped bound")
    return brentq(g, lo, hi, xtol=1e-15 * hi, rtol=4 * np.finfo(float).eps)


# ---------------------------------------------------------------------------------------------------
# 1-D column

def column_matrices(N, m, k_contacts, c_contacts=None, sparse=None):
    """M, K, C of a vertical 1-D chain of N particles on a fixed floor (tridiagonal), as a Matrices triple.

    Particle 1 is on top, particle N on the floor. m: one mass or N masses (m[i-1] of particle i).
    k_contacts[i-1], c_contacts[i-1]: stiffness and damping of the contact *below* particle i, so
    contact N is the floor (it acts on particle N only). c_contacts=None means no damping.
    sparse=None: scipy.sparse CSR when N > DENSE_MAX_DOFS, else dense arrays; True/False forces it."""
    N = int(N)
    if N < 1:
        raise ValueError(f"N must be >= 1, got {N}")
    m = np.broadcast_to(np.asarray(m, dtype=float), (N,)).copy()
    sparse = N > DENSE_MAX_DOFS if sparse is None else bool(sparse)

    def chain(k, name):
        k = np.asarray(k, dtype=float)
        if k.shape != (N,):
            raise ValueError(f"{name} must have N={N} entries (contact below each particle), got {k.shape}")
        diag = k.copy()         # the contact below particle i acts on particle i ...
        diag[1:] += k[:-1]      # ... and on particle i+1 below it (except the floor contact)
        off = -k[:-1]           # coupling of particles i and i+1 through contact i
        A = scipy.sparse.diags([off, diag, off], [-1, 0, 1], format="csr")
        return A if sparse else A.toarray()

    K = chain(k_contacts, "k_contacts")
    C = chain(np.zeros(N) if c_contacts is None else c_contacts, "c_contacts")
    M = scipy.sparse.diags(m, format="csr") if sparse else np.diag(m)
    return Matrices(M, K, C)


def uniform_column_omegas(N, k, m):
    """Analytic eigen-frequencies of column_matrices(N, m, [k]*N): the fixed-free chain,
    omega_j = 2 sqrt(k/m) sin((2j-1) pi / (2 (2N+1))), j = 1..N (ascending)."""
    j = np.arange(1, int(N) + 1)
    return 2.0 * math.sqrt(k / m) * np.sin((2 * j - 1) * math.pi / (2 * (2 * N + 1)))


# ---------------------------------------------------------------------------------------------------
# YADE scenes

_COMPONENTS = ("x", "y", "z", "rx", "ry", "rz")
_BLOCK_FLAG = {"x": "x", "y": "y", "z": "z", "rx": "X", "ry": "Y", "rz": "Z"}


def _skew(r):
    """[r]_x with [r]_x w = r x w."""
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _is_frictional(phys):
    return getattr(phys, "tangensOfFrictionAngle", 0.0) > 0 and getattr(phys, "ks", 0.0) > 0


def _damping(phys, b1, b2):
    """(cn, cs) of a contact, as its law applies them to v_{n-1/2}."""
    if type(phys).__name__ in ("MindlinPhys", "MindlinCapillaryPhys") and not hasattr(phys, "cn"):
        # Law2_ScGeom_MindlinPhys_Mindlin keeps cn, cs in local variables: redo its formulas
        if phys.betan == 0 and phys.betas == 0 and phys.beta == 0:
            return 0.0, 0.0
        masses = [b.state.mass for b in (b1, b2) if b.dynamic]
        if not masses:  # two fixed bodies: no dof to damp
            return 0.0, 0.0
        mbar = masses[0] if len(masses) == 1 else masses[0] * masses[1] / (masses[0] + masses[1])
        if phys.betan != 0 or phys.betas != 0:
            return (2 * math.sqrt(mbar * phys.kn) * phys.betan, 2 * math.sqrt(mbar * max(phys.ks, 0.0)) * phys.betas)
        A = 2.0 * phys.beta * (phys.kno / mbar) ** -0.4 / 3
        return A * phys.kn, A * phys.kn
    return float(getattr(phys, "cn", 0.0)), float(getattr(phys, "cs", 0.0))


def scene_matrices(O=None, friction=None):
    """Linearised M, K, C of the current YADE scene, as a SceneMatrices (sparse CSR, M diagonal).

    For each real interaction whose phys has kn (NormShearPhys: NSDPhys, MindlinPhys, FrictPhys ...):
    - stiffness kn n n^T on the relative contact displacement, plus ks (I - n n^T) when friction is
      active for that contact; kn, ks are read from the phys, so the law must keep them equal to the
      current *tangent* stiffnesses (NSD and Hertz-Mindlin do; a linear law's kn is its stiffness);
    - damping cn n n^T (+ cs (I - n n^T) with friction): NSDPhys.cn = eta delta^xi, any phys's cn/cs
      attributes, or for MindlinPhys the law's own formulas (2 betan sqrt(m_bar kn), ...);
    - masses body.state.mass and, with rotations, inertias body.state.inertia.
    Non-dynamic bodies are fixed (their dofs are not unknowns), blocked dofs (State.blockedDOFs) are
    removed, and dofs that no contact touches are dropped.

    friction: None = per contact, active when tan(friction angle) > 0 and ks > 0; True = every contact
    with ks > 0; False = normal springs only. Rotational dofs enter when some contact is frictional or
    a normal force acts off the centre of a body that can turn (a clump, a box, a facet): the contact
    displacement is then (x2 + theta2 x r2) - (x1 + theta1 x r1) with lever arms r = contactPoint - body
    position (what the laws use for torques; ~R n for spheres), giving a symmetric B^T D B per contact.

    Bodies are the ones that carry the dofs, as NewtonIntegrator moves them: a clump member's contact acts
    on its clump (its mass and inertia, r from the clump's centre); members have no dofs of their own.
    Rotational mass: NewtonIntegrator's exact aspherical integrator (exactAsphericalRot, an aspherical body
    with no rotation blocked) uses R diag(I) R^T with I = State.inertia principal in the body's frame R =
    State.ori: such a body's rotational dofs are rotations about its principal axes (the rows of dofs name
    them rx, ry, rz), B's block [r]_x R; every other body has diag(I) in global axes, as the spherical
    integrator divides torques by inertia component-wise.

    Not modelled: geometric stiffness of the normal force (rotation of n, relative size F_n/(kn R)),
    sliding contacts (a sticking spring is assumed: conservative), the O(delta/R) lever-arm difference of
    ScGeom's avoidGranularRatcheting kinematics, the gyroscopic terms of spinning aspherical bodies and
    NewtonIntegrator's (non-linear, Cundall) damping."""
    if O is None:
        from yade import O
    newtons = [e for e in O.engines if type(e).__name__ == "NewtonIntegrator" and not e.dead]
    exact_aspherical = any(e.exactAsphericalRot for e in newtons)

    def carrier(body):
        """The body whose state carries body's dofs (its clump for a clump member)."""
        return O.bodies[body.clumpId] if body.isClumpMember else body

    def turns(body, r, n):
        """Whether a force along n at lever arm r turns body (not for a sphere: r is along n)."""
        free_rot = any(f not in body.state.blockedDOFs for f in "XYZ")
        return body.dynamic and free_rot and np.linalg.norm(np.cross(r, n)) > 1e-6 * np.linalg.norm(r)

    def lever_arms(I):
        cp = np.array(I.geom.contactPoint, dtype=float)
        shift = np.zeros(3)
        if O.periodic:
            shift = np.array(O.cell.hSize, dtype=float) @ np.array(I.cellDist, dtype=float)
        d1, d2 = carrier(O.bodies[I.id1]), carrier(O.bodies[I.id2])
        return d1, d2, cp - np.array(d1.state.pos, dtype=float), cp - (np.array(d2.state.pos, dtype=float) + shift)

    contacts = []
    with_rot = False
    for I in O.interactions:
        if not I.isReal or not hasattr(I.phys, "kn"):
            continue
        phys = I.phys
        frict = bool(friction) if friction is not None else _is_frictional(phys)
        frict = frict and getattr(phys, "ks", 0.0) > 0
        d1, d2, r1, r2 = lever_arms(I)
        n = np.array(I.geom.normal, dtype=float)
        with_rot |= frict or turns(d1, r1, n) or turns(d2, r2, n)
        contacts.append((I, frict, d1, d2, r1, r2))

    index = {}
    masses = []

    def frame(body):
        """R (global = R principal) if body's rotations are about its principal axes, else None."""
        blocked = body.state.blockedDOFs
        if not (exact_aspherical and body.aspherical and not any(f in blocked for f in "XYZ")):
            return None
        Rm = body.state.ori.toRotationMatrix()
        return np.array([[Rm[i, j] for j in range(3)] for i in range(3)], dtype=float)

    def dof_columns(body):
        """[(matrix index, component)] of the free dofs of body (none if it is fixed)."""
        if not body.dynamic:
            return []
        blocked = body.state.blockedDOFs
        out = []
        for c in _COMPONENTS[: 6 if with_rot else 3]:
            if _BLOCK_FLAG[c] in blocked:
                continue
            key = (body.id, c)
            if key not in index:
                index[key] = len(masses)
                k = _COMPONENTS.index(c)
                masses.append(body.state.mass if k < 3 else body.state.inertia[k - 3])
            out.append((index[key], _COMPONENTS.index(c)))
        return out

    rows, cols, kv, cv = [], [], [], []
    for I, frict, b1, b2, r1, r2 in contacts:
        phys, geom = I.phys, I.geom
        n = np.array(geom.normal, dtype=float)
        nn = np.outer(n, n)
        P = np.eye(3) - nn
        kn = float(phys.kn)
        cn, cs = _damping(phys, O.bodies[I.id1], O.bodies[I.id2])
        D_k = kn * nn + (float(phys.ks) * P if frict else 0.0)
        D_c = cn * nn + (cs * P if frict else 0.0)
        # B (3 x 12) maps (x1, theta1, x2, theta2) to the relative contact displacement
        rot1, rot2 = _skew(r1), -_skew(r2)
        if with_rot:
            F1, F2 = frame(b1), frame(b2)
            rot1 = rot1 if F1 is None else rot1 @ F1
            rot2 = rot2 if F2 is None else rot2 @ F2
        blocks = [-np.eye(3), rot1, np.eye(3), rot2]
        idx, Bcols = [], []
        for body, off in ((b1, 0), (b2, 2)):
            for i, comp in dof_columns(body):
                blk = blocks[off + (comp >= 3)]
                idx.append(i)
                Bcols.append(blk[:, comp % 3])
        if not idx:
            continue
        B = np.array(Bcols).T
        Ke, Ce = B.T @ D_k @ B, B.T @ D_c @ B
        ii, jj = np.meshgrid(idx, idx, indexing="ij")
        rows.append(ii.ravel())
        cols.append(jj.ravel())
        kv.append(Ke.ravel())
        cv.append(Ce.ravel())
    n = len(masses)
    if n == 0:
        empty = scipy.sparse.csr_matrix((0, 0))
        return SceneMatrices(empty, empty, empty, [])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    K = scipy.sparse.csr_matrix((np.concatenate(kv), (rows, cols)), shape=(n, n))
    C = scipy.sparse.csr_matrix((np.concatenate(cv), (rows, cols)), shape=(n, n))
    K.sum_duplicates()
    C.sum_duplicates()
    # drop dofs no contact acts on (e.g. rotations of a body whose contacts are all frictionless)
    scale = max(abs(K).max(), abs(C).max(), 1e-300)
    touched = (np.asarray(abs(K).sum(axis=1)).ravel() + np.asarray(abs(C).sum(axis=1)).ravel()) > 1e-14 * scale
    keep = np.flatnonzero(touched)
    K, C = K[keep][:, keep].tocsr(), C[keep][:, keep].tocsr()
    dofs = [None] * len(masses)
    for key, i in index.items():
        dofs[i] = key
    m = np.asarray(masses, dtype=float)[keep]
    return SceneMatrices(scipy.sparse.diags(m, format="csr"), K, C, [dofs[i] for i in keep])


def scene_critical_dt(O=None, friction=None, method="auto"):
    """Exact leapfrog stability limit of the current YADE scene linearised about its present state:
    critical_dt(scene_matrices(O, friction)). Contact damping (NSDPhys.cn ...) lowers it; it is valid
    while the contacts keep their current tangent stiffnesses (small motions about the present state)."""
    return critical_dt(scene_matrices(O, friction)[:3], method=method)
