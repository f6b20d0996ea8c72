"""Batched EM for many GMM-HMMs at once: hmmlearn's ``GMMHMM.fit`` update, vectorised.

The per-sign HMMs of §III-D are trained by EM (Baum-Welch). hmmlearn runs it one model
at a time and, inside each iteration, one sequence at a time. Here every model of a fit
(all classes, all restarts) advances together: the forward and backward recursions loop
over time steps only, each step covering every sequence of every model (rows sorted by
length, so a step touches only the sequences still running); emissions and sufficient
statistics are matrix products over all frames of a model.

The update is hmmlearn 0.3.3's for ``params="tmcw"`` (start probabilities fixed), with
its priors: Dirichlet ``transmat_prior`` and ``weights_prior``, the Gaussian prior of the
means (``means_prior``, ``means_weight``) and the inverse-gamma prior of the diagonal or
spherical variances (``covars_prior``, ``covars_weight``), including hmmlearn's choice of
centring the variance statistics on the means *before* the update. The stopping rule is
hmmlearn's ``ConvergenceMonitor``: stop after ``n_iter`` iterations or when the
log-likelihood gains less than ``tol``. Initial parameters come from hmmlearn's own
``_init`` (k-means), so a fit starts where ``GMMHMM.fit`` starts and follows it to
rounding. Departure: a model whose parameters or log-likelihood stop being finite is
stopped and reported as failed at once (hmmlearn would run on with NaNs to ``n_iter``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["EmProblem", "EmResult", "fit_batch", "forward_loglik"]

_LOG_2PI = np.log(2 * np.pi)
#: Variances below this are summed as written (no expansion) in the densities.
_DIRECT_BELOW = 1e-6


@dataclass
class EmProblem:
    """One model to train: its data and its initial parameters and priors.

    Parameters
    ----------
    data : int
        Index into the ``datasets`` passed to :func:`fit_batch` (restarts share one).
    startprob, transmat : ndarray of shape (S,), (S, S)
    weights : ndarray of shape (S, M)
    means : ndarray of shape (S, M, D)
    covars : ndarray of shape (S, M, D) (diag) or (S, M) (spherical)
    transmat_prior, weights_prior, means_prior, means_weight, covars_prior, covars_weight
        hmmlearn's priors, broadcast as hmmlearn's ``_fix_priors_shape`` does.
    """

    data: int
    startprob: NDArray[np.float64]
    transmat: NDArray[np.float64]
    weights: NDArray[np.float64]
    means: NDArray[np.float64]
    covars: NDArray[np.float64]
    transmat_prior: NDArray[np.float64] | float
    weights_prior: NDArray[np.float64]
    means_prior: NDArray[np.float64]
    means_weight: NDArray[np.float64]
    covars_prior: NDArray[np.float64]
    covars_weight: NDArray[np.float64]

    @classmethod
    def from_model(cls, data: int, model: Any) -> EmProblem:
        """The problem of an initialised hmmlearn ``GMMHMM`` (its parameters and priors)
        on dataset ``data``."""
        return cls(data=data, startprob=model.startprob_, transmat=model.transmat_,
                   weights=model.weights_, means=model.means_, covars=model.covars_,
                   transmat_prior=model.transmat_prior, weights_prior=model.weights_prior,
                   means_prior=model.means_prior, means_weight=model.means_weight,
                   covars_prior=model.covars_prior, covars_weight=model.covars_weight)


@dataclass
class EmResult:
    """A trained model: parameters as in :class:`EmProblem`, the EM history, or the error."""

    transmat: NDArray[np.float64] | None = None
    weights: NDArray[np.float64] | None = None
    means: NDArray[np.float64] | None = None
    covars: NDArray[np.float64] | None = None
    history: list[float] = field(default_factory=list)
    n_iter: int = 0
    error: str | None = None


class _Stack:
    """Parameters of K models padded to S_max states (padding states are unreachable)."""

    def __init__(self, problems: Sequence[EmProblem], spherical: bool):
        self.spherical = spherical
        s_max = max(p.transmat.shape[0] for p in problems)
        m, d = problems[0].means.shape[1:]
        k = len(problems)
        self.n_states = np.array([p.transmat.shape[0] for p in problems])
        self.real = np.arange(s_max)[None, :] < self.n_states[:, None]          # (K, S)

        def pad(name: str, fill: float, shape: tuple[int, ...]) -> NDArray[np.float64]:
            out = np.full((k, s_max) + shape, fill)
            for i, p in enumerate(problems):
                a = np.broadcast_to(np.asarray(getattr(p, name), float),
                                    (self.n_states[i],) + shape)
                out[i, :self.n_states[i]] = a
            return out

        cshape = (m,) if spherical else (m, d)
        self.weights = pad("weights", 1.0 / m, (m,))
        self.means = pad("means", 0.0, (m, d))
        self.covars = pad("covars", 1.0, cshape)
        self.weights_prior = pad("weights_prior", 2.0, (m,))
        self.means_prior = pad("means_prior", 0.0, (m, d))
        self.means_weight = pad("means_weight", 0.0, (m,))
        self.covars_prior = pad("covars_prior", 0.0, cshape)
        self.covars_weight = pad("covars_weight", 0.5, cshape)
        self.startprob = np.zeros((k, s_max))
        self.transmat = np.zeros((k, s_max, s_max))
        self.transmat_prior = np.ones((k, s_max, s_max))
        for i, p in enumerate(problems):
            s = self.n_states[i]
            self.startprob[i, :s] = p.startprob
            self.transmat[i, :s, :s] = p.transmat
            self.transmat_prior[i, :s, :s] = np.broadcast_to(p.transmat_prior, (s, s))
        self._dummy = (self.weights.copy(), self.means.copy(), self.covars.copy())

    def reset_padding(self) -> None:
        """Put the padding states back to their harmless dummy parameters."""
        pad = ~self.real
        for arr, dummy in zip((self.weights, self.means, self.covars), self._dummy):
            arr[pad] = dummy[pad]

    def full_covars(self, k: int) -> NDArray[np.float64]:
        cv = self.covars[k]
        if self.spherical:
            return np.repeat(cv[:, :, None], self.means.shape[3], axis=2)
        return cv

    def component_logdens(self, k: int, X: NDArray[np.float64], X2: NDArray[np.float64]
                          ) -> NDArray[np.float64]:
        """log(w_sm N(x | mu_sm, diag cv_sm)) of every frame: (F, S, M).

        As hmmlearn: variances floored at the smallest positive float. Expanded into
        matrix products; a component with a variance below ``_DIRECT_BELOW`` (one
        collapsing on a few frames) is summed as written, where the expansion would
        cancel.
        """
        s, m, d = self.means.shape[1:]
        cv = np.maximum(self.full_covars(k), np.finfo(float).tiny)   # (S, M, D)
        iv = 1.0 / cv
        mu = self.means[k]
        with np.errstate(divide="ignore"):
            log_w = np.log(self.weights[k])
        log_det = np.log(cv).sum(axis=2)
        const = log_w - 0.5 * (d * _LOG_2PI + log_det + (mu * mu * iv).sum(axis=2))
        with np.errstate(over="ignore", invalid="ignore"):
            comp = X @ (mu * iv).reshape(s * m, d).T - 0.5 * (X2 @ iv.reshape(s * m, d).T)
            comp = comp.reshape(-1, s, m) + const
            for si, mi in np.argwhere((cv < _DIRECT_BELOW).any(axis=2)):
                comp[:, si, mi] = log_w[si, mi] - 0.5 * (
                    d * _LOG_2PI + log_det[si, mi]
                    + ((X - mu[si, mi]) ** 2 / cv[si, mi]).sum(axis=1))
        return comp


class _Layout:
    """Sequences of the active models as rows, sorted by length (longest first).

    ``frames`` of the active models are concatenated ("model frames"); ``gather`` (N, T)
    indexes them per row and time step (``-1``-padding points at an extra zero frame),
    ``flat`` maps every model frame to its position in a row-major (N, T) array.
    """

    def __init__(self, active: NDArray[np.intp], data_of: NDArray[np.intp],
                 lengths: Sequence[NDArray[np.intp]]):
        lens, model, start = [], [], []
        self.frame_offset = np.zeros(len(active) + 1, dtype=np.intp)
        for j, k in enumerate(active):
            ln = lengths[data_of[k]]
            lens.append(ln)
            model.append(np.full(ln.size, j))
            start.append(self.frame_offset[j] + np.concatenate([[0], np.cumsum(ln)[:-1]]))
            self.frame_offset[j + 1] = self.frame_offset[j] + ln.sum()
        lens_a, model_a, start_a = map(np.concatenate, (lens, model, start))
        order = np.argsort(-lens_a, kind="stable")
        self.lengths = lens_a[order]
        self.model = model_a[order]                     # index into ``active``
        n_frames = int(self.frame_offset[-1])
        t_max = int(self.lengths[0])
        steps = np.arange(t_max)
        valid = steps[None, :] < self.lengths[:, None]
        self.gather = np.where(valid, start_a[order][:, None] + steps, n_frames)
        self.flat = np.empty(n_frames, dtype=np.intp)
        self.flat[self.gather[valid]] = np.flatnonzero(valid)
        self.row_of_frame = self.flat // t_max
        # rows still running at step t: the first running[t] rows
        self.running = (self.lengths[None, :] > steps[:, None]).sum(axis=1)
        self.t_max = t_max
        self.n_active = len(active)
        self._by_model = np.argsort(self.model, kind="stable")
        self._model_start = np.searchsorted(self.model[self._by_model], np.arange(len(active)))

    def per_model(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """Sum of per-row ``values`` (N, ...) over each active model's rows: (K, ...)."""
        return np.add.reduceat(values[self._by_model], self._model_start, axis=0)


def _logsumexp_states(x: NDArray[np.float64], axis: int) -> NDArray[np.float64]:
    """log-sum-exp over a short axis of states by pairwise ``logaddexp`` (exact for
    ``-inf``, faster than a reduction over an axis of length 3)."""
    index = (slice(None),) * axis
    out = x[index + (0,)].copy()
    for i in range(1, x.shape[axis]):
        np.logaddexp(out, x[index + (i,)], out=out)
    return out


def _forward(E: NDArray[np.float64], log_start: NDArray[np.float64],
             log_trans: NDArray[np.float64], lay: _Layout
             ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Log forward variables (N, T, S) and each row's log-likelihood (N,)."""
    n, t_max, s = E.shape
    alpha = np.zeros((n, t_max, s))
    alpha[:, 0] = log_start + E[:, 0]
    for t in range(1, t_max):
        r = lay.running[t]
        alpha[:r, t] = _logsumexp_states(alpha[:r, t - 1, :, None] + log_trans[:r], 1) \
            + E[:r, t]
    last = alpha[np.arange(n), lay.lengths - 1]
    return alpha, _logsumexp_states(last, 1)


def _backward(E: NDArray[np.float64], log_trans: NDArray[np.float64],
              alpha: NDArray[np.float64], ll: NDArray[np.float64], lay: _Layout
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Log backward variables (N, T, S) and each row's expected transition counts (N, S, S)."""
    n, t_max, s = E.shape
    beta = np.zeros((n, t_max, s))
    xi = np.zeros((n, s, s))
    for t in range(t_max - 2, -1, -1):
        r = lay.running[t + 1]
        y = log_trans[:r] + (E[:r, t + 1] + beta[:r, t + 1])[:, None, :]
        beta[:r, t] = _logsumexp_states(y, 2)
        y += (alpha[:r, t] - ll[:r, None])[:, :, None]
        xi[:r] += np.exp(y)
    return beta, xi


def _row_arrays(stack: _Stack, active: NDArray[np.intp], lay: _Layout
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    with np.errstate(divide="ignore"):
        log_start = np.log(stack.startprob[active])[lay.model]
        log_trans = np.log(stack.transmat[active])[lay.model]
    return log_start, log_trans


def _emissions(stack: _Stack, active: NDArray[np.intp], data_of: NDArray[np.intp],
               X: Sequence[NDArray[np.float64]], X2: Sequence[NDArray[np.float64]],
               lay: _Layout) -> tuple[NDArray[np.float64], list[NDArray[np.float64]]]:
    """Per-row log emissions (N, T, S), and per active model the posterior of each
    mixture component given the state, (F, S, M)."""
    s = stack.means.shape[1]
    mixes, state_ll = [], []
    for k in active:
        c = stack.component_logdens(k, X[data_of[k]], X2[data_of[k]])     # (F, S, M)
        top = np.maximum(c.max(axis=2), -1e300)
        e = np.exp(c - top[:, :, None])
        total = e.sum(axis=2)
        state_ll.append(np.log(total) + top)
        mixes.append(e / total[:, :, None])
    state_ll.append(np.zeros((1, s)))                  # what padding steps point at
    return np.concatenate(state_ll)[lay.gather], mixes


def forward_loglik(problems: Sequence[EmProblem],
                   datasets: Sequence[tuple[NDArray[np.float64], NDArray[np.intp]]],
                   spherical: bool = False) -> NDArray[np.float64]:
    """Total log-likelihood of each problem's dataset under its (current) parameters."""
    stack = _Stack(problems, spherical)
    data_of = np.array([p.data for p in problems])
    X = [np.asarray(x, float) for x, _ in datasets]
    X2 = [x * x for x in X]
    lengths = [np.asarray(ln, dtype=np.intp) for _, ln in datasets]
    active = np.arange(len(problems))
    lay = _Layout(active, data_of, lengths)
    E, _ = _emissions(stack, active, data_of, X, X2, lay)
    log_start, log_trans = _row_arrays(stack, active, lay)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        _, ll = _forward(E, log_start, log_trans, lay)
    return lay.per_model(ll)


def fit_batch(problems: Sequence[EmProblem],
              datasets: Sequence[tuple[NDArray[np.float64], NDArray[np.intp]]], *,
              n_iter: int, tol: float, spherical: bool = False,
              on_done: Callable[[int], None] | None = None) -> list[EmResult]:
    """Run EM on every problem together; one :class:`EmResult` per problem, in order.

    Parameters
    ----------
    problems : sequence of EmProblem
    datasets : sequence of (X, lengths)
        ``X`` (F, D) the concatenated frames, ``lengths`` (n_sequences,) their split.
    n_iter, tol : int, float
        hmmlearn's stopping rule, per model.
    spherical : bool
        Variances of shape (S, M) (one per component) instead of (S, M, D).
    on_done : callable, optional
        Called with the problem's index whenever a model stops.
    """
    stack = _Stack(problems, spherical)
    data_of = np.array([p.data for p in problems], dtype=np.intp)
    X = [np.asarray(x, float) for x, _ in datasets]
    X2 = [x * x for x in X]
    lengths = [np.asarray(ln, dtype=np.intp) for _, ln in datasets]
    results = [EmResult() for _ in problems]
    active = np.arange(len(problems))
    lay = _Layout(active, data_of, lengths)
    for it in range(int(n_iter)):
        with np.errstate(invalid="ignore", divide="ignore", over="ignore", under="ignore"):
            E, mixes = _emissions(stack, active, data_of, X, X2, lay)
            log_start, log_trans = _row_arrays(stack, active, lay)
            alpha, ll = _forward(E, log_start, log_trans, lay)
            beta, xi = _backward(E, log_trans, alpha, ll, lay)
            log_gamma = (alpha + beta).reshape(-1, alpha.shape[2])[lay.flat] \
                - ll[lay.row_of_frame, None]
            gamma = np.exp(log_gamma)                                    # (model frames, S)
            ll_model = lay.per_model(ll)
            trans = lay.per_model(xi)
            _mstep(stack, active, data_of, X, X2, mixes, gamma, trans, lay)
        stack.reset_padding()
        finished = []
        for j, k in enumerate(active):
            h = results[k].history
            h.append(float(ll_model[j]))
            results[k].n_iter = it + 1
            real = stack.real[k]
            params_ok = (np.isfinite(ll_model[j])
                         and np.isfinite(stack.weights[k][real]).all()
                         and np.isfinite(stack.means[k][real]).all()
                         and np.isfinite(stack.covars[k][real]).all()
                         and np.isfinite(stack.transmat[k]).all())
            if not params_ok:
                results[k].error = "EM produced non-finite parameters"
                finished.append(j)
            elif it + 1 == n_iter or (len(h) >= 2 and h[-1] - h[-2] < tol):
                finished.append(j)
        if finished:
            for j in finished:
                k = active[j]
                s = stack.n_states[k]
                r = results[k]
                if r.error is None:
                    r.transmat = stack.transmat[k, :s, :s].copy()
                    r.weights = stack.weights[k, :s].copy()
                    r.means = stack.means[k, :s].copy()
                    r.covars = stack.covars[k, :s].copy()
                if on_done is not None:
                    on_done(int(k))
            active = np.delete(active, finished)
            if active.size == 0:
                break
            lay = _Layout(active, data_of, lengths)
    return results


def _mstep(stack: _Stack, active: NDArray[np.intp], data_of: NDArray[np.intp],
           X: Sequence[NDArray[np.float64]], X2: Sequence[NDArray[np.float64]],
           mixes: list[NDArray[np.float64]], gamma: NDArray[np.float64],
           trans: NDArray[np.float64], lay: _Layout) -> None:
    """hmmlearn's ``GMMHMM._do_mstep`` (``params="tmcw"``) for the active models, in place."""
    k_act = active.size
    s, m, d = stack.means.shape[1:]
    post_mix = np.empty((k_act, s, m))
    sx = np.empty((k_act, s, m, d))
    sx2 = np.empty((k_act, s, m, d))
    mu_old = stack.means[active]
    c_n = np.empty((k_act, s, m, d))
    for j, k in enumerate(active):
        g = gamma[lay.frame_offset[j]:lay.frame_offset[j + 1]]             # (F, S)
        gm = (g[:, :, None] * mixes[j]).reshape(g.shape[0], s * m)
        x = X[data_of[k]]
        post_mix[j] = gm.sum(axis=0).reshape(s, m)
        sx[j] = (gm.T @ x).reshape(s, m, d)
        sx2[j] = (gm.T @ X2[data_of[k]]).reshape(s, m, d)
        # sum of post (x - mu_old)^2, expanded; where the expansion cancels (a component
        # collapsing on few frames), summed as written
        c_n[j] = sx2[j] - 2 * mu_old[j] * sx[j] + mu_old[j] ** 2 * post_mix[j][..., None]
        for si, mi in np.argwhere((c_n[j] <= 1e-6 * sx2[j]).any(axis=-1)):
            c_n[j, si, mi] = gm[:, si * m + mi] @ (x - mu_old[j, si, mi]) ** 2
    post = post_mix.sum(axis=2)
    # transitions: Dirichlet prior, forbidden transitions stay 0
    A_old = stack.transmat[active]
    A = np.maximum(stack.transmat_prior[active] - 1 + trans, 0)
    A = np.where(A_old == 0, 0, A)
    row = A.sum(axis=2, keepdims=True)
    stack.transmat[active] = A / np.where(row == 0, 1, row)
    # mixture weights
    a1 = stack.weights_prior[active] - 1
    w = (post_mix + a1) / (post + a1.sum(axis=2))[:, :, None]
    stack.weights[active] = w
    # means (statistics centred on the old means, as hmmlearn does)
    lam, mus = stack.means_weight[active], stack.means_prior[active]
    m_n = lam[..., None] * mus + sx
    m_d = post_mix + lam
    m_d[(w == 0) & (m_n == 0).all(axis=-1)] = 1
    mu = m_n / m_d[..., None]
    stack.means[active] = mu
    alphas, betas = stack.covars_prior[active], stack.covars_weight[active]
    if stack.spherical:
        c_n = lam * ((mu - mus) ** 2).sum(axis=-1) + 2 * betas + c_n.sum(axis=-1)
        c_d = d * (post_mix + 1) + 2 * (alphas + 1)
    else:
        c_n = lam[..., None] * (mu - mus) ** 2 + 2 * betas + c_n
        c_d = post_mix[..., None] + 1 + 2 * (alphas + 1)
    stack.covars[active] = c_n / c_d
