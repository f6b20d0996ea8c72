"""Label-free adaptation of the skeleton forest from one population to another
(simulated signers → real people).

A forest trained on simulated signers meets real people whose bodies, stances and
tracker offsets differ from the simulator's, and who perform each gesture in their own
way. Every step here reads the test people's unlabelled instances (their pooled vectors
and the person each belongs to), never their labels; it is transductive, like the
within-person smoothing of :mod:`jsl.recognizer.skeleton`:

1. *Per-person standardisation* (:func:`standardise_per_person`): every pooled value of
   every instance is centred and scaled by the mean and standard deviation over all the
   instances of the same person, on both sides (each simulated signer by theirs, each
   real person by theirs). Every person performs every gesture, so a person's mean is a
   neutral reference: body size, stance and the tracker's per-person offsets cancel. A
   simulated signer's mean weighs every label equally (:func:`balanced_weights`), since
   a gesture with several scripts has more training sequences than the others.
2. *Within-person smoothing* (:func:`~jsl.recognizer.skeleton.smooth_within_person`):
   each test person's vote shares, as at leave-one-subject-out.
3. *Self-training* (:func:`adapt_transfer`): the most confident ``fraction`` of the test
   instances predicted as each class (confidence: the smoothed vote share of the
   predicted class) join the training set under their predicted labels, the forest is
   fitted again, and the test set predicted again; ``rounds`` times. The forest learns
   the real people's ways of performing from its own surest guesses.

Departures: the paper trains and tests on one person's real recordings and has no such
step. Per-person standardisation alone hurt real → real leave-one-subject-out on MSRC-12,
and self-training on each held-out person, with or without it, gained nothing there
(``docs/msrc12.md`` section 3); both help simulated → real (section 4). CORAL (matching
the covariance of the simulated pooled vectors to the real ones) and class weights were
measured and not kept.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from .skeleton import smooth_within_person

__all__ = ["AdaptSettings", "AdaptRound", "balanced_weights", "standardise_per_person",
           "most_confident_per_class", "adapt_rounds", "adapt_transfer"]


class _ProbabilisticClassifier(Protocol):
    classes_: NDArray[Any]

    def fit(self, X: NDArray[np.float64], y: NDArray[Any]) -> Any: ...

    def predict_proba(self, X: NDArray[np.float64]) -> NDArray[np.float64]: ...


@dataclass(frozen=True)
class AdaptSettings:
    """How :func:`adapt_transfer` adapts a forest to its test people (module docstring).

    Parameters
    ----------
    standardise : bool, default True
        Step 1, per-person standardisation of the pooled vectors on both sides.
    smooth : bool, default True
        Step 2, within-person smoothing of the test people's vote shares.
    self_train_fraction : float in (0, 1], default 0.5
        Step 3: the share of the test instances predicted as each class that are taken
        as training instances.
    self_train_rounds : int >= 0, default 2
        Step 3: refits (0: no self-training).
    person_neighbours, person_self_weight : int, float, default 3, 0.2
        Step 2's :func:`~jsl.recognizer.skeleton.smooth_within_person` settings.

    Chosen on the development people p01-p10 of MSRC-12 (``docs/msrc12.md`` section 4).
    """

    standardise: bool = True
    smooth: bool = True
    self_train_fraction: float = 0.5
    self_train_rounds: int = 2
    person_neighbours: int = 3
    person_self_weight: float = 0.2

    def __post_init__(self) -> None:
        if not 0.0 < self.self_train_fraction <= 1.0:
            raise ValueError(f"self_train_fraction must lie in (0, 1], got "
                             f"{self.self_train_fraction}")
        if self.self_train_rounds < 0:
            raise ValueError(f"self_train_rounds must be >= 0, got {self.self_train_rounds}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def balanced_weights(labels: Sequence[Any], people: Sequence[Any]) -> NDArray[np.float64]:
    """Instance weights under which every label of every person weighs the same.

    Returns
    -------
    weights : ndarray of shape (n,)
        ``1 / count`` of the instance's (person, label) pair.
    """
    keys = [(str(p), str(lb)) for p, lb in zip(people, labels, strict=True)]
    count: dict[tuple[str, str], int] = {}
    for k in keys:
        count[k] = count.get(k, 0) + 1
    return np.array([1.0 / count[k] for k in keys])


def standardise_per_person(pooled: NDArray[np.floating], people: Sequence[Any],
                           weights: NDArray[np.floating] | None = None) -> NDArray[np.float64]:
    """Every column centred and scaled by its mean and standard deviation over the rows of
    the same person.

    Parameters
    ----------
    pooled : ndarray of shape (n, d)
        One pooled vector per instance (:func:`~jsl.recognizer.skeleton.temporal_pool`).
    people : sequence of length n
        The person of each instance.
    weights : ndarray of shape (n,), optional
        Row weights of the means and deviations (e.g. :func:`balanced_weights`).

    Returns
    -------
    ndarray of shape (n, d)
        A column that is constant within a person (or a person with one instance) is
        centred only.
    """
    x = np.array(pooled, dtype=np.float64)
    who = np.asarray([str(p) for p in people])
    if x.ndim != 2 or len(who) != len(x):
        raise ValueError(f"pooled must be (n, d) with one person a row, got shape {x.shape} "
                         f"and {len(who)} people")
    w = np.ones(len(x)) if weights is None else np.asarray(weights, dtype=np.float64)
    for person in np.unique(who):
        rows = who == person
        mean = np.average(x[rows], axis=0, weights=w[rows])
        x[rows] -= mean
        sd = np.sqrt(np.average(x[rows] ** 2, axis=0, weights=w[rows]))
        x[rows] /= np.where(sd > 1e-9, sd, 1.0)
    return x


def most_confident_per_class(proba: NDArray[np.floating], fraction: float) -> NDArray[np.bool_]:
    """The ``fraction`` of the rows predicted as each class (argmax) with the highest
    probability of that class (at least one row of every predicted class).

    Returns
    -------
    ndarray of shape (n,), dtype bool
    """
    p = np.asarray(proba, dtype=np.float64)
    pred, conf = p.argmax(axis=1), p.max(axis=1)
    keep = np.zeros(len(p), dtype=bool)
    for c in np.unique(pred):
        rows = np.flatnonzero(pred == c)
        surest = rows[np.argsort(-conf[rows], kind="stable")]
        keep[surest[:int(np.ceil(fraction * len(rows)))]] = True
    return keep


@dataclass(frozen=True)
class AdaptRound:
    """One round of :func:`adapt_rounds`.

    Attributes
    ----------
    round : int
        0: the forest fitted on the training set alone (after step 1); r: after r refits.
    classes : ndarray of shape (n_classes,)
    forest_proba : ndarray of shape (n_test, n_classes)
        The forest's own vote shares for the test instances.
    proba : ndarray of shape (n_test, n_classes)
        The same after step 2 (``forest_proba`` itself when ``settings.smooth`` is off).
    """

    round: int
    classes: NDArray[Any]
    forest_proba: NDArray[np.float64]
    proba: NDArray[np.float64]


def adapt_rounds(make_classifier: Callable[[], _ProbabilisticClassifier],
                 train_pooled: NDArray[np.floating], train_labels: Sequence[Any],
                 train_people: Sequence[Any], test_pooled: NDArray[np.floating],
                 test_people: Sequence[Any], settings: AdaptSettings = AdaptSettings()
                 ) -> Iterator[AdaptRound]:
    """Every round of :func:`adapt_transfer`, from the plain fit (round 0) to the last refit
    (round ``settings.self_train_rounds``); same parameters. Rounds are computed as they
    are asked for."""
    y = np.asarray([str(lb) for lb in train_labels])
    xs = np.asarray(train_pooled, dtype=np.float64)
    xt = np.asarray(test_pooled, dtype=np.float64)
    who = np.asarray([str(p) for p in test_people])
    if len(y) != len(xs) or len(who) != len(xt):
        raise ValueError("one label and one person per training row, one person per test row")
    if settings.standardise:
        xs = standardise_per_person(xs, train_people, balanced_weights(y, train_people))
        xt = standardise_per_person(xt, who)

    def fit_predict(r: int, x: NDArray[np.float64], labels: NDArray[Any]) -> AdaptRound:
        clf = make_classifier()
        clf.fit(x, labels)
        forest = np.asarray(clf.predict_proba(xt), dtype=np.float64)
        proba = forest.copy()
        if settings.smooth:
            for person in np.unique(who):
                rows = who == person
                proba[rows] = smooth_within_person(forest[rows], settings.person_neighbours,
                                                   settings.person_self_weight)
        return AdaptRound(r, np.asarray(clf.classes_), forest, proba)

    step = fit_predict(0, xs, y)
    yield step
    for r in range(1, settings.self_train_rounds + 1):
        keep = most_confident_per_class(step.proba, settings.self_train_fraction)
        pseudo = step.classes[step.proba[keep].argmax(axis=1)]
        # every class keeps its training rows, so the class order stays the same
        step = fit_predict(r, np.vstack([xs, xt[keep]]), np.concatenate([y, pseudo]))
        yield step


def adapt_transfer(make_classifier: Callable[[], _ProbabilisticClassifier],
                   train_pooled: NDArray[np.floating], train_labels: Sequence[Any],
                   train_people: Sequence[Any], test_pooled: NDArray[np.floating],
                   test_people: Sequence[Any], settings: AdaptSettings = AdaptSettings()
                   ) -> tuple[NDArray[Any], NDArray[np.float64]]:
    """Train on one population, adapted to the unlabelled test people (module docstring).

    Parameters
    ----------
    make_classifier : callable
        Returns a new unfitted classifier with ``fit``, ``predict_proba`` and
        ``classes_`` (the forest: ``sklearn.ensemble.ExtraTreesClassifier``).
    train_pooled, test_pooled : ndarray of shape (n_train, d), (n_test, d)
        Pooled vectors.
    train_labels, train_people : sequences of length n_train
    test_people : sequence of length n_test
        The person of each test instance (its label is never given).
    settings : AdaptSettings

    Returns
    -------
    classes : ndarray of shape (n_classes,)
    proba : ndarray of shape (n_test, n_classes)
        The adapted class probabilities of the test instances (the last of
        :func:`adapt_rounds`).
    """
    *_, last = adapt_rounds(make_classifier, train_pooled, train_labels, train_people,
                            test_pooled, test_people, settings)
    return last.classes, last.proba
