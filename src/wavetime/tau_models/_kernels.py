"""Numba kernels of the τ̃ model family: structure functions, the autocovariances of the
sampled (smoothed, noisy) increments, and their exact banded Gaussian likelihood.

Kinds (``kind`` argument): 0 = ``iou`` (rate ``r1`` = α), 1 = ``ou`` (``r1`` = κ),
2 = ``ouf`` (``r1`` = a₀ = ακ, ``r2`` = a₁ = α + κ). Everything at unit diffusion (σ = 1 for
``iou``/``ouf``, σ_τ = 1 for ``ou``); see :mod:`wavetime.tau_models.likelihood` for the
derivation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _rho_car2(a0, a1, tau):  # pragma: no cover - numba
    """Autocorrelation ρ(τ) of the stationary CAR(2) y'' = −a₁y' − a₀y + W' (any roots).

    ρ = e^{−ζτ}[cosh(ντ) + (ζ/ν) sinh(ντ)], ζ = a₁/2, ν² = ζ² − a₀ (cos/sin for ν² < 0,
    1 + ζτ at the double root); written with decaying exponentials only (no overflow)."""
    z = 0.5 * a1
    nu2 = z * z - a0
    t = abs(tau)
    if nu2 > 1e-12 * z * z:
        nu = math.sqrt(nu2)
        # roots −κ = −(ζ − ν), −α = −(ζ + ν)
        ka = z - nu
        al = z + nu
        return (al * math.exp(-ka * t) - ka * math.exp(-al * t)) / (al - ka)
    if nu2 < -1e-12 * z * z:
        om = math.sqrt(-nu2)
        return math.exp(-z * t) * (math.cos(om * t) + z / om * math.sin(om * t))
    return math.exp(-z * t) * (1.0 + z * t)


@njit(cache=True)
def structure(kind, r1, r2, tau):  # pragma: no cover - numba
    """D(τ) = Var(τ̃(t+τ) − τ̃(t)) at unit diffusion."""
    t = abs(tau)
    if kind == 0:
        x = r1 * t
        return (x + math.expm1(-x)) / r1**3
    if kind == 1:
        return -math.expm1(-r1 * t) / r1
    var = 1.0 / (2.0 * r1 * r2)
    return 2.0 * var * (1.0 - _rho_car2(r1, r2, t))


@njit(cache=True)
def _structure_grid(kind, r1, r2, dt, n):  # pragma: no cover - numba
    """:func:`structure` at 0, dt, …, (n − 1) dt, the member's constants computed once (the
    same arithmetic per point as :func:`structure`; half its cost on the smoothing grid)."""
    out = np.empty(n)
    if kind == 0:
        c = r1**3
        for i in range(n):
            x = r1 * (i * dt)
            out[i] = (x + math.expm1(-x)) / c
        return out
    if kind == 1:
        for i in range(n):
            out[i] = -math.expm1(-r1 * (i * dt)) / r1
        return out
    var2 = 2.0 * (1.0 / (2.0 * r1 * r2))
    z = 0.5 * r2
    nu2 = z * z - r1
    if nu2 > 1e-12 * z * z:
        nu = math.sqrt(nu2)
        ka = z - nu
        al = z + nu
        den = al - ka
        for i in range(n):
            t = i * dt
            out[i] = var2 * (1.0 - (al * math.exp(-ka * t) - ka * math.exp(-al * t)) / den)
    elif nu2 < -1e-12 * z * z:
        om = math.sqrt(-nu2)
        zo = z / om
        for i in range(n):
            t = i * dt
            out[i] = var2 * (1.0 - math.exp(-z * t) * (math.cos(om * t) + zo * math.sin(om * t)))
    else:
        for i in range(n):
            t = i * dt
            out[i] = var2 * (1.0 - math.exp(-z * t) * (1.0 + z * t))
    return out


@njit(cache=True)
def increment_gammas(kind, r1, r2, lam, d, dt, m, nlag):  # pragma: no cover - numba
    """γ(0 … nlag−1) of the increments of the m-point moving average of τ̃ sampled every d,
    plus white error of variance λ on the samples (γ(0) += 2λ, γ(1) −= λ)."""
    g = np.zeros(nlag)
    kk = int(round(d / dt)) if m > 1 else 0
    if m > 1 and abs(kk * dt - d) <= 1e-9 * d:
        # every argument is on the dt grid: D once per grid point (|D| is even), not 3(2m−1)
        # times per lag
        top = (nlag - 1) * kk + (m - 1) + kk
        dg = _structure_grid(kind, r1, r2, dt, top + 1)
        for j in range(nlag):
            acc = 0.0
            for ell in range(-(m - 1), m):
                i0 = j * kk + ell
                c = 0.5 * (dg[abs(i0 + kk)] + dg[abs(i0 - kk)]) - dg[abs(i0)]
                acc += (m - abs(ell)) * c
            g[j] = acc / (m * m)
    else:
        for j in range(nlag):
            acc = 0.0
            for ell in range(-(m - 1), m):
                tau = j * d + ell * dt
                c = 0.5 * (structure(kind, r1, r2, tau + d) + structure(kind, r1, r2, tau - d))
                c -= structure(kind, r1, r2, tau)
                acc += (m - abs(ell)) * c
            g[j] = acc / (m * m)
    g[0] += 2.0 * lam
    if nlag > 1:
        g[1] -= lam
    return g


@njit(cache=True)
def _cov_w(g, phi, s, t):  # pragma: no cover - numba
    """Cov(W_s, W_t), W_i = x_i − Σ_{a=1}^{min(i,p)} φ_a x_{i−a}, from γ = ``g``."""
    p = phi.size
    acc = 0.0
    for a in range(min(s, p) + 1):
        ca = 1.0 if a == 0 else -phi[a - 1]
        for b in range(min(t, p) + 1):
            cb = 1.0 if b == 0 else -phi[b - 1]
            acc += ca * cb * g[abs((t - b) - (s - a))]
    return acc


@njit(cache=True)
def band_sums(x, xmat, g, phi, q):  # pragma: no cover - numba
    """Banded LDLᵀ likelihood sums of the increments ``x`` (design ``xmat``, N × k).

    The covariance of W (AR filter ``phi`` applied, unit Jacobian) is zero beyond lag q.
    Returns (Σ log d, Σ z_w²/d, Σ z_X z_w/d (k), Σ z_X z_Xᵀ/d (k × k)); Σ log d = NaN when
    the covariance is not positive definite for these parameters."""
    n = x.size
    k = xmat.shape[1]
    p = phi.size
    lo = np.zeros((n, q + 1))  # lo[i, i − j] = L(i, j), j < i
    dd = np.empty(n)
    zw = np.empty(n)
    zx = np.empty((n, k))
    s_logd = 0.0
    s_ww = 0.0
    s_xw = np.zeros(k)
    s_xx = np.zeros((k, k))
    wx = np.empty(k)
    cw = np.empty(q + 1)  # Cov(W_s, W_{s+j}) for s >= p (stationary part)
    for j in range(q + 1):
        cw[j] = _cov_w(g, phi, p, p + j)
    for i in range(n):
        wi = x[i]
        for c in range(k):
            wx[c] = xmat[i, c]
        for a in range(1, min(i, p) + 1):
            wi -= phi[a - 1] * x[i - a]
            for c in range(k):
                wx[c] -= phi[a - 1] * xmat[i - a, c]
        j0 = max(0, i - q)
        for j in range(j0, i):
            acc = cw[i - j] if j >= p else _cov_w(g, phi, j, i)
            for kk in range(max(j0, j - q), j):
                acc -= lo[i, i - kk] * lo[j, j - kk] * dd[kk]
            lo[i, i - j] = acc / dd[j]
        acc = cw[0] if i >= p else _cov_w(g, phi, i, i)
        for kk in range(j0, i):
            lk = lo[i, i - kk]
            acc -= lk * lk * dd[kk]
            wi -= lk * zw[kk]
            for c in range(k):
                wx[c] -= lk * zx[kk, c]
        if not acc > 0.0:
            return math.nan, math.nan, s_xw, s_xx
        dd[i] = acc
        zw[i] = wi
        for c in range(k):
            zx[i, c] = wx[c]
        s_logd += math.log(acc)
        s_ww += wi * wi / acc
        for c in range(k):
            s_xw[c] += wx[c] * wi / acc
            for c2 in range(k):
                s_xx[c, c2] += wx[c] * wx[c2] / acc
    return s_logd, s_ww, s_xw, s_xx


@njit(cache=True)
def ar_phi(kind, r1, r2, d):  # pragma: no cover - numba
    """φ of the AR part with roots e^{r_i d} (see ``likelihood.ar_filter``)."""
    if kind < 2:
        out = np.empty(1)
        out[0] = math.exp(-r1 * d)
        return out
    z = 0.5 * r2
    nu2 = z * z - r1
    c = math.cosh(math.sqrt(nu2) * d) if nu2 >= 0 else math.cos(math.sqrt(-nu2) * d)
    out = np.empty(2)
    out[0] = 2.0 * math.exp(-z * d) * c
    out[1] = -math.exp(-r2 * d)
    return out


@njit(cache=True)
def sums_at(kind, r1, r2, lam, x, xmat, d, dt, m, h0):  # pragma: no cover - numba
    """:func:`band_sums` at (rates, λ): the member's γ and AR filter built here."""
    p = 2 if kind == 2 else 1
    q = h0 + p - 1
    g = increment_gammas(kind, r1, r2, lam, d, dt, m, q + p + 1)
    return band_sums(x, xmat, g, ar_phi(kind, r1, r2, d), q)


@njit(cache=True)
def gls(s_xw, s_xx):  # pragma: no cover - numba
    """GLS with k <= 2 columns: (reduction c'A⁻¹c, β̂₀, β̂₁, ok) (β̂ NaN beyond k)."""
    k = s_xw.size
    if k == 0:
        return 0.0, math.nan, math.nan, True
    if k == 1:
        if not s_xx[0, 0] > 0:
            return 0.0, math.nan, math.nan, False
        b0 = s_xw[0] / s_xx[0, 0]
        return b0 * s_xw[0], b0, math.nan, True
    det = s_xx[0, 0] * s_xx[1, 1] - s_xx[0, 1] * s_xx[1, 0]
    if not det > 0:
        return 0.0, math.nan, math.nan, False
    b0 = (s_xx[1, 1] * s_xw[0] - s_xx[0, 1] * s_xw[1]) / det
    b1 = (s_xx[0, 0] * s_xw[1] - s_xx[1, 0] * s_xw[0]) / det
    return b0 * s_xw[0] + b1 * s_xw[1], b0, b1, True


@njit(cache=True)
def concentrated(kind, r1, r2, lam, x, xmat, d, dt, m, h0):  # pragma: no cover - numba
    """ℓ_c at (rates, λ) with the mean (GLS, k <= 2 columns) and σ² profiled; −inf if not PD.

    Returns (ℓ_c, σ̂², β̂₀, β̂₁) (β̂ NaN beyond the columns)."""
    s_logd, s_ww, s_xw, s_xx = sums_at(kind, r1, r2, lam, x, xmat, d, dt, m, h0)
    if not math.isfinite(s_logd):
        return -math.inf, math.nan, math.nan, math.nan
    red, b0, b1, ok = gls(s_xw, s_xx)
    n = x.size
    sig2 = (s_ww - red) / n
    if not (ok and sig2 > 0 and math.isfinite(sig2)):
        return -math.inf, sig2, b0, b1
    ll = -0.5 * (n * math.log(2.0 * math.pi) + s_logd + n * math.log(sig2) + n)
    return ll, sig2, b0, b1


@njit(cache=True)
def negll_theta(kind, th, lam0, x, xmat, d, dt, m, h0):  # pragma: no cover - numba
    """The optimiser's objective: −ℓ_c at θ = (log rate(s), p), 1e300 where −inf."""
    if kind == 2:
        r1 = math.exp(th[0])
        r2 = math.exp(th[1])
    else:
        r1 = math.exp(th[0])
        r2 = 0.0
    lam = lam0 * math.sinh(th[th.size - 1])
    ll = concentrated(kind, r1, r2, lam, x, xmat, d, dt, m, h0)[0]
    if not math.isfinite(ll):
        return 1e300
    return -ll


@njit(cache=True)
def grid_best(kind, grid, lam0, x, xmat, d, dt, m, h0):  # pragma: no cover - numba
    """The row of ``grid`` (G × k starts θ) with the smallest :func:`negll_theta` (the first
    of equal ones); one call instead of G from Python."""
    best = 0
    fbest = math.inf
    for i in range(grid.shape[0]):
        f = negll_theta(kind, grid[i], lam0, x, xmat, d, dt, m, h0)
        if f < fbest:
            best = i
            fbest = f
    return best


@njit(cache=True)
def nelder_mead(  # pragma: no cover - numba
    kind, th0, step, lo, hi, lam0, x, xmat, d, dt, m, h0, xatol, fatol, maxfev
):
    """Nelder-Mead on :func:`negll_theta` (scipy's coefficients 1, 2, ½, ½; trial points clipped
    into [lo, hi] as scipy does with bounds). Returns (θ, f, n_evals, converged)."""
    k = th0.size
    sim = np.empty((k + 1, k))
    fs = np.empty(k + 1)
    sim[0] = th0
    for i in range(k):
        sim[i + 1] = th0
        sim[i + 1, i] += step[i]
    nfev = 0
    for i in range(k + 1):
        for j in range(k):
            sim[i, j] = min(max(sim[i, j], lo[j]), hi[j])
        fs[i] = negll_theta(kind, sim[i], lam0, x, xmat, d, dt, m, h0)
        nfev += 1
    conv = False
    while nfev < maxfev:
        order = np.argsort(fs)
        sim = sim[order]
        fs = fs[order]
        dx = 0.0
        for i in range(1, k + 1):
            for j in range(k):
                dx = max(dx, abs(sim[i, j] - sim[0, j]))
        df = 0.0
        for i in range(1, k + 1):
            df = max(df, abs(fs[i] - fs[0]))
        if dx <= xatol and df <= fatol:
            conv = True
            break
        cen = np.zeros(k)
        for i in range(k):
            cen += sim[i]
        cen /= k
        xr = np.minimum(np.maximum(2.0 * cen - sim[k], lo), hi)
        fr = negll_theta(kind, xr, lam0, x, xmat, d, dt, m, h0)
        nfev += 1
        if fr < fs[0]:
            xe = np.minimum(np.maximum(3.0 * cen - 2.0 * sim[k], lo), hi)
            fe = negll_theta(kind, xe, lam0, x, xmat, d, dt, m, h0)
            nfev += 1
            if fe < fr:
                sim[k] = xe
                fs[k] = fe
            else:
                sim[k] = xr
                fs[k] = fr
            continue
        if fr < fs[k - 1]:
            sim[k] = xr
            fs[k] = fr
            continue
        if fr < fs[k]:  # outside contraction
            xc = np.minimum(np.maximum(1.5 * cen - 0.5 * sim[k], lo), hi)
            fc = negll_theta(kind, xc, lam0, x, xmat, d, dt, m, h0)
            nfev += 1
            if fc <= fr:
                sim[k] = xc
                fs[k] = fc
                continue
        else:  # inside contraction
            xc = np.minimum(np.maximum(0.5 * cen + 0.5 * sim[k], lo), hi)
            fc = negll_theta(kind, xc, lam0, x, xmat, d, dt, m, h0)
            nfev += 1
            if fc < fs[k]:
                sim[k] = xc
                fs[k] = fc
                continue
        for i in range(1, k + 1):  # shrink towards the best
            sim[i] = sim[0] + 0.5 * (sim[i] - sim[0])
            fs[i] = negll_theta(kind, sim[i], lam0, x, xmat, d, dt, m, h0)
            nfev += 1
    best = np.argmin(fs)
    return sim[best].copy(), fs[best], nfev, conv


@njit(cache=True)
def loglik_sigma(kind, r1, r2, sig2, noise_var, x, xmat, d, dt, m, h0):  # pragma: no cover - numba
    """ℓ at (rates, σ², s²) with the mean at its GLS maximiser (for the information)."""
    s_logd, s_ww, s_xw, s_xx = sums_at(kind, r1, r2, noise_var / sig2, x, xmat, d, dt, m, h0)
    if not math.isfinite(s_logd):
        return -math.inf
    red, _, _, ok = gls(s_xw, s_xx)
    if not ok:
        return -math.inf
    n = x.size
    return -0.5 * (n * math.log(2.0 * math.pi) + s_logd + n * math.log(sig2) + (s_ww - red) / sig2)


@njit(cache=True)
def _info_ll(kind, form, c, k, full, lam0, noise_var, x, xmat, d, dt, m, h0):  # pragma: no cover
    """ℓ at reported coordinates ``c`` = (chart (k), log σ[, p]) (``fit._report_chart``:
    ``form`` 0 log rate, 1 real ouf (log α, log κ), 2 complex ouf (log ζ, log ω)); ``full``:
    p is the last coordinate, else the error variance is ``noise_var``."""
    if form == 0:
        r1 = math.exp(c[0])
        r2 = 0.0
    elif form == 1:
        r1 = math.exp(c[0] + c[1])
        r2 = math.exp(c[0]) + math.exp(c[1])
    else:
        r1 = math.exp(2 * c[0]) + math.exp(2 * c[1])
        r2 = 2 * math.exp(c[0])
    sig2 = math.exp(2 * c[k])
    nv = lam0 * math.sinh(c[k + 1]) * sig2 if full else noise_var
    return loglik_sigma(kind, r1, r2, sig2, nv, x, xmat, d, dt, m, h0)


@njit(cache=True)
def info_hessian(  # pragma: no cover - numba
    kind, form, th, k, full, lam0, noise_var, x, xmat, d, dt, m, h0, h, h2, h4
):
    """Central-difference Hessian of :func:`_info_ll` at ``th`` (step h, ``h2`` = h², ``h4`` =
    4h²): the arithmetic of ``stats.integrated_ou._num_hessian`` in one compiled call (~35
    likelihoods per fit called from Python cost ~1.5 ms per NGSIM pair)."""
    n = th.size
    hess = np.empty((n, n))
    f0 = _info_ll(kind, form, th, k, full, lam0, noise_var, x, xmat, d, dt, m, h0)
    for i in range(n):
        for j in range(i, n):
            if i == j:
                xp = th.copy()
                xm = th.copy()
                xp[i] += h
                xm[i] -= h
                fp = _info_ll(kind, form, xp, k, full, lam0, noise_var, x, xmat, d, dt, m, h0)
                fm = _info_ll(kind, form, xm, k, full, lam0, noise_var, x, xmat, d, dt, m, h0)
                hess[i, i] = (fp - 2.0 * f0 + fm) / h2
            else:
                pp = th.copy()
                pm = th.copy()
                mp = th.copy()
                mm = th.copy()
                pp[i] += h
                pp[j] += h
                pm[i] += h
                pm[j] -= h
                mp[i] -= h
                mp[j] += h
                mm[i] -= h
                mm[j] -= h
                f1 = _info_ll(kind, form, pp, k, full, lam0, noise_var, x, xmat, d, dt, m, h0)
                f2 = _info_ll(kind, form, pm, k, full, lam0, noise_var, x, xmat, d, dt, m, h0)
                f3 = _info_ll(kind, form, mp, k, full, lam0, noise_var, x, xmat, d, dt, m, h0)
                f4 = _info_ll(kind, form, mm, k, full, lam0, noise_var, x, xmat, d, dt, m, h0)
                hess[i, j] = (f1 - f2 - f3 + f4) / h4
                hess[j, i] = hess[i, j]
    return hess
