"""A numpy port of cow.m (Tomasi, van den Berg & Andersson 2004), the peer for COW timings.

Vectorised as cow.m is: for each end node, all allowed arcs and channels at once. Multichannel semantics as in
METHOD §2 (one warp for all channels; `global` centring = one mean over points x channels); the remainder of
each sequence goes to its last segment (the true remainder, as motionstyle does).
"""
import numpy as np


def cow(T, X, seg, slack, power=1, centering="global", split=False):
    """Returns (sample boundaries, benefit, warped sample). T: nT x ch, X: nX x ch (rows = frames)."""
    T = np.asarray(T, float)
    X = np.asarray(X, float)
    if T.ndim == 1:
        T, X = T[:, None], X[:, None]
    nT, nX = len(T), len(X)
    nseg = (nT - 1) // (seg - 1)
    if split:
        LT = np.full(nseg, (nT - 1) // nseg)
        LX = np.full(nseg, (nX - 1) // nseg)
    else:
        if (nX - 1) // (seg - 1) != nseg:
            raise ValueError("different segment counts")
        LT = np.full(nseg, seg - 1)
        LX = np.full(nseg, seg - 1)
    LT[-1] += (nT - 1) - LT.sum()
    LX[-1] += (nX - 1) - LX.sum()
    if min(LT.min(), LX.min()) <= slack + 2:
        raise ValueError("slack too large for the segment")
    bT = np.concatenate([[0], np.cumsum(LT)])
    bX = np.concatenate([[0], np.cumsum(LX)])
    k = np.arange(nseg + 1)
    reach = slack * np.minimum(k, nseg - k)
    lo, hi = bX - reach, bX + reach
    slacks = np.arange(-slack, slack + 1)
    value = [np.full(hi[i] - lo[i] + 1, -np.inf) for i in range(nseg + 1)]
    back = [np.zeros(hi[i] - lo[i] + 1, dtype=int) for i in range(nseg + 1)]
    value[0][0] = 0.0
    for s in range(nseg):
        c = LT[s]
        a = LX[s] + slacks
        pos = np.arange(c + 1)[:, None] * a[None, :] / c
        idx = np.floor(pos).astype(int)
        w = pos - idx
        idx[-1, :] -= 1
        w[-1, :] = 1.0
        Tseg = T[bT[s]:bT[s + 1] + 1]
        Tc = Tseg - (Tseg.mean() if centering == "global" else Tseg.mean(0))
        nt = np.sqrt((Tc ** 2).sum())
        npts = c + 1
        for node_i, node in enumerate(range(lo[s + 1], hi[s + 1] + 1)):
            prev = node - a
            ok = (prev >= lo[s]) & (prev <= hi[s])
            if not ok.any():
                continue
            pv = prev[ok]
            ind = pv[None, :] + idx[:, ok]
            Xl, Xr = X[ind], X[ind + 1]
            Xi = Xl + w[:, ok][:, :, None] * (Xr - Xl)
            num = np.einsum("jc,jac->a", Tc, Xi)
            sq = (Xi ** 2).sum(axis=(0, 2))
            if centering == "global":
                nx = np.sqrt(sq - Xi.sum(axis=(0, 2)) ** 2 / (npts * X.shape[1]))
            else:
                nx = np.sqrt(sq - (Xi.sum(axis=0) ** 2).sum(axis=1) / npts)
            with np.errstate(divide="ignore", invalid="ignore"):
                r = num / (nt * nx)
            r[~np.isfinite(r)] = 0.0
            cand = value[s][pv - lo[s]] + r ** power
            best = int(np.argmax(cand))
            value[s + 1][node_i] = cand[best]
            back[s + 1][node_i] = pv[best]
    bounds = [nX - 1]
    for s in range(nseg, 0, -1):
        bounds.append(back[s][bounds[-1] - lo[s]])
    bounds = bounds[::-1]
    warped = np.empty((nT, X.shape[1]))
    for s in range(nseg):
        t = np.arange(bT[s], bT[s + 1] + 1)
        q = bounds[s] + (t - bT[s]) * (bounds[s + 1] - bounds[s]) / (bT[s + 1] - bT[s])
        for ch in range(X.shape[1]):
            warped[t, ch] = np.interp(q, np.arange(nX), X[:, ch])
    return np.array(bounds), value[nseg][-1], warped
