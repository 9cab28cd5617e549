"""Run a fitted contact classifier in a real-time loop, one 200 Hz sample at a time.

:class:`StreamingClassifier` keeps the last samples in a ring buffer, watches the contact
flag, predicts on the voting windows of a contact classifier (its
:func:`~skcontact.deployment.deployment_spec`: a :class:`~skcontact.ContactClassifier`,
an AugmentedClassifier, a SeedEnsemble, a ChannelScaler pipeline) as their last sample
arrives (every ``vote.stride`` samples after ``offset_ms``), votes with the classifier's own
:class:`~skcontact.MajorityVote` rule (early decisions included) and returns a
:class:`Decision` as soon as the vote decides. Its windows and votes are those of the
classifier's ``predict``, so replaying a recording gives the offline decisions.

An exit cascade (:class:`~skcontact.cascade.ExitCascade`, its
:class:`~skcontact.deployment.CascadeSpec`) streams the same way: one ring buffer for
every exit, each exit's windows predicted as their last sample arrives, and the
cascade's :class:`~skcontact.exit_rule.ExitRule` resolving the exits in order as each
completes (:meth:`ExitCascade.predict_with_latency` offline).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Mapping

import numpy as np

from ..choices import ON_BAD_SAMPLE
from ..datasets.channels import (
    DEFAULT_FEATURES,
    ERRORS,
    N_JOINTS,
    check_features,
    feature_block,
)
from ..utils import check_choice
from ._contract import deployment_spec
from ._decision import Decision
from ._stream_exit import StreamExit, exit_backends

#: Reasons a sample is flagged: wrong shape, non-finite value, time stamp not after the
#: previous one (or too early), samples missing before it.
FLAGS = ("shape", "nan", "time", "gap")

#: Compute times of this many recent predictions are kept (:meth:`compute_times_ms`).
COMPUTE_LOG = 4096

_WAITING, _CLASSIFYING, _DECIDED = "waiting", "classifying", "decided"


class StreamingClassifier:
    """A fitted contact classifier fed one sample at a time.

    Call :meth:`update` with every robot sample (200 Hz) and its contact flag. The onset is
    the first sample whose flag is set; window k of the contact (k = 0 … N_p - 1) ends
    (exclusively) ``offset_ms + k * stride`` samples after it, exactly as offline
    (:meth:`ContactClassifier.predict_proba_windows`), and is predicted on as soon as its
    last sample arrives. The classifier's vote (``vote_``, with its early-decision rules)
    decides; :meth:`update` then returns a :class:`Decision`. A contact, once triggered, is
    classified to its decision even if the flag drops (offline segments have a fixed
    span); after the decision the classifier waits for a sample with the flag off before
    it looks for the next onset.

    Nothing is allocated per sample in the numpy code: samples go into a preallocated
    ring buffer (twice the needed history, written twice, so every window is one
    contiguous slice) and windows are copied into a preallocated model input.

    **Bad samples** never raise: a sample of the wrong shape, with NaN/inf, or with a
    time stamp not after the previous one is flagged, and so is a gap (a time step longer
    than ``(1 + time_tolerance)`` periods, i.e. missing samples). ``on_bad_sample`` says
    what happens:

    * ``"skip"``: a bad sample is dropped (it takes no slot in the buffer); gaps are
      ignored (the next sample is taken as the next one on the grid).
    * ``"hold"``: a bad sample takes the last good sample's values; a gap is filled with
      copies of the last good sample (at most enough to finish a contact and refill the
      buffer), so the buffer stays on the 200 Hz grid.
    * ``"abstain"``: as ``"hold"``, but a contact whose voting windows hold a replaced or
      filled sample gets an abstention (``Decision.label is None``) instead of a class.

    Under every policy the reasons go into ``Decision.flags`` and the counters of
    :attr:`status`. A contact whose first window reaches back before the first sample
    (since the start or :meth:`reset`) is abstained on (``reason="history"``).

    **An exit cascade** (:class:`~skcontact.cascade.ExitCascade` or its
    :class:`~skcontact.deployment.CascadeSpec`): every exit's windows are cut from the one
    ring buffer (the longest exit's history) and predicted as their last sample arrives,
    each exit with its own backend and vote; when exit k's last window is in, the
    cascade's rule (:meth:`~skcontact.exit_rule.ExitRule.resolve`) stops at it or goes on
    to exit k+1, so the decision comes at the exit time, as
    :meth:`ExitCascade.predict_with_latency` decides offline. ``Decision.exit`` names the
    exit; ``proba`` is its vote's scores. An exit whose windows met a problem (history
    before the first sample, a replaced sample under ``"abstain"``, a non-finite model
    output) makes the contact an abstention when that exit is evaluated, not before (a
    later exit's windows never matter to a contact an earlier one decides).

    A time stamp not after the previous one (a re-sent sample, a clock that went back)
    flags that one sample; a stamp one period after the latest stamp received is on time
    even if that one was flagged, so the stream resynchronises at once. A flag that stays
    on for longer than ``max_contact_ms`` is reported as stuck (:attr:`status`).

    Parameters
    ----------
    classifier : fitted contact classifier or DeploymentSpec
        A :class:`~skcontact.ContactClassifier`, an
        :class:`~skcontact.training.AugmentedClassifier`, a
        :class:`~skcontact.training.SeedEnsemble` (the members' mean), a pipeline of
        :class:`~skcontact.training.ChannelScaler` and one of these (the stream takes raw
        samples: the scaling is folded into the model) — anything
        :func:`~skcontact.deployment.deployment_spec` takes; or an exit cascade. Its spec
        gives the geometry (length, offset, sampling rate), the vote and the model.
    backend : {"auto", "torch", "torchscript", "onnxruntime", "estimator"} or callable, \
default="auto"
        Inference backend (:func:`~skcontact.deployment.make_backend`): "auto" is the
        fastest this installation has (onnxruntime when installed, else eager PyTorch),
        or the estimator's own ``predict_proba`` with a warning naming the reason for a
        model without a window module (a forest on summary features, an sktime
        classifier). A callable ``x -> probabilities`` on float32
        ``(1, n_channels, length)`` is used as it is (e.g. an
        :class:`~skcontact.deployment.OnnxRuntimeBackend` built from a saved file). A
        cascade gets one backend per exit: a name (each exit's own; "auto" may pick the
        estimator backend for one exit and onnxruntime for another), or a sequence of one
        name or callable per exit.
    n_threads : int or None, default=1
        Inference threads during each prediction (restored after it); None leaves them.
    on_bad_sample : {"skip", "hold", "abstain"}, default="hold"
        Policy for bad samples and gaps, see above.
    features : sequence of str, default=("tau_J", "e", "de")
        Feature blocks (7 joints each) that raw samples and :meth:`replay` turn into the
        classifier's channels; names of :data:`skcontact.datasets.FEATURES`.
    time_tolerance : float, default=0.5
        Accepted deviation of a time step from the sampling period, as a fraction of it.
    max_contact_ms : float or None, default=10000
        A contact flag on for longer than this (updates with the flag on in a row, at the
        sampling period each) counts as stuck: :attr:`status` reports it
        (``contact_stuck``, ``stuck_contacts``). A stuck flag hides every later onset, as
        the classifier waits for the flag to drop before it looks for the next one. None
        turns the check off.

    Attributes
    ----------
    spec : DeploymentSpec or CascadeSpec
        What the classifier gave (:func:`~skcontact.deployment.deployment_spec`).
    classes_ : ndarray
        The classifier's labels.
    backend : callable or tuple of callable
        The backend (a cascade: one per exit).
    n_channels : int
        Channels per sample.
    length, offset, stride, n_predictions : int or None
        Geometry in samples: window length, Δoffset, prediction stride and N_p (None for
        a cascade: each exit has its own, ``spec.exits[k].schedule``).
    period_ms : float
        Sampling period.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(24, 4, 100)).astype("float32")        # onset at index 40
    >>> y = np.repeat(["human", "pvc"], 12)
    >>> X[y == "pvc", 0, 40:] += 1.0
    >>> clf = ContactClassifier(
    ...     windows=ContactWindows(offset_ms=15, step=4),
    ...     estimator=GRUClassifier(module__hidden_size=8, max_epochs=5, verbose=0),
    ...     vote=MajorityVote(n_predictions=5), random_state=0,
    ... ).fit(X, y)
    >>> stream = StreamingClassifier(clf)
    >>> for t in range(100):                   # the first contact, sample by sample
    ...     decision = stream.update(X[0, :, t], contact=t >= 40)
    ...     if decision is not None:
    ...         break
    >>> decision.label == clf.predict(X[:1])[0], decision.n_predictions, t
    (True, 5, 54)
    >>> round(decision.latency_ms - decision.compute_ms, 6)   # 15 ms + 4 x 15 ms
    75.0
    >>> [d.label for d in stream.replay_contacts(X[:3])] == clf.predict(X[:3]).tolist()
    True
    """

    def __init__(
        self,
        classifier,
        *,
        backend="auto",
        n_threads=1,
        on_bad_sample="hold",
        features=DEFAULT_FEATURES,
        time_tolerance=0.5,
        max_contact_ms=10_000.0,
    ):
        spec = deployment_spec(classifier)
        self.classifier = classifier
        self.spec = spec
        self.on_bad_sample = check_choice(on_bad_sample, "on_bad_sample", ON_BAD_SAMPLE)
        self.features = check_features(features)
        if not 0 <= time_tolerance < 1:
            raise ValueError(f"time_tolerance must be in [0, 1), got {time_tolerance!r}")
        self.time_tolerance = float(time_tolerance)
        if max_contact_ms is not None and not (
            isinstance(max_contact_ms, (int, float)) and max_contact_ms > 0
        ):
            raise ValueError(f"max_contact_ms must be > 0 or None, got {max_contact_ms!r}")
        self.max_contact_ms = max_contact_ms

        # the decision schedules (one, or a cascade's exits) and copies of their votes:
        # changing ``classifier.vote_`` later needs a new stream
        cascade = spec.decision == "cascade"
        specs = spec.exits if cascade else (spec,)
        self.rule = spec.rule if cascade else None
        self.classes_ = spec.classes
        self.n_channels = int(spec.n_features_in)
        self.period_ms = specs[0].schedule.period_ms
        schedule = None if cascade else spec.schedule
        self.length = None if cascade else schedule.length
        self.offset = None if cascade else schedule.offset
        self.n_predictions = None if cascade else schedule.n_windows
        self.stride = None if cascade else schedule.step
        self._stuck_after = (
            -1 if max_contact_ms is None else max(1, math.ceil(max_contact_ms / self.period_ms))
        )

        # history needed when a window is predicted on: ``length`` samples, plus those that
        # arrived since its end (1 at the onset for offset 0, more for negative offsets);
        # twice that, written twice, so every window is one contiguous slice
        self._capacity = max(s.schedule.length + max(0, 1 - s.schedule.offset)
                             for s in specs)
        self._ring = np.zeros((2 * self._capacity, self.n_channels), dtype=np.float32)
        # per-slot row views of the ring, made once: writing a sample creates no arrays
        self._slots = list(self._ring)
        self._row = np.zeros(self.n_channels)
        self._last_good = np.zeros(self.n_channels)
        self._zeros = np.zeros(self.n_channels)

        self._log = np.zeros(COMPUTE_LOG)
        self._logged = 0
        backends = exit_backends(backend, specs, n_threads, cascade)
        self._exits = [StreamExit(s, b, self._ring) for s, b in zip(specs, backends,
                                                                  strict=True)]
        self.backend = tuple(backends) if cascade else backends[0]
        # the earliest window start after the onset, and the most samples a gap is filled
        # with: enough to finish a contact and refill the ring
        self._reach = min(e.reach for e in self._exits)
        self._max_fill = self._capacity + max(e.span for e in self._exits) + 1
        for exit_ in self._exits:
            exit_.warm_up()  # first calls initialise lazily; keep that out of the loop
        self.reset()

    # -- state --------------------------------------------------------------------------
    def reset(self) -> None:
        """Start a new stream: forget the history, any contact in progress and the
        bad-sample counters (the compute-time log is kept)."""
        self._ring.fill(0.0)
        self._last_good.fill(0.0)
        self._clock = 0
        self._write = 0
        self._state = _WAITING
        self._last_time = None
        self._last_stamp = math.nan  # the latest finite stamp received, flagged or not
        self._last_bad = -1
        self._last_bad_reason = None
        self._last_contact = False
        self._counts = dict.fromkeys(FLAGS, 0)
        self._contact_run = 0
        self._stuck = 0
        self.last_flag = None
        self.last_compute_ms = 0.0
        self._pending = 0
        for exit_ in self._exits:
            exit_.vote.reset()

    @property
    def status(self) -> dict:
        """A snapshot: ``state`` ("waiting", "classifying", "decided"), ``n_samples`` on
        the clock, ``predictions`` of the current contact, ``last_flag`` (reason of the
        latest call's bad sample or None), ``bad_samples`` (count per reason),
        ``contact_stuck`` (the contact flag has been on for more than ``max_contact_ms``)
        and ``stuck_contacts`` (how often that happened)."""
        return {
            "state": self._state,
            "n_samples": self._clock,
            "predictions": sum(exit_.vote.n for exit_ in self._exits),
            "last_flag": self.last_flag,
            "bad_samples": dict(self._counts),
            "contact_stuck": self._stuck_after > 0 and self._contact_run >= self._stuck_after,
            "stuck_contacts": self._stuck,
        }

    # -- the loop -----------------------------------------------------------------------
    def update(self, sample, contact, time=None) -> Decision | None:
        """Take one sample; return the contact's :class:`Decision` when it is decided.

        Parameters
        ----------
        sample : array-like of shape (n_channels,) or mapping
            The classifier's channels for this time step (e.g. the 21 features
            tau_J, q_d - q, dq_d - dq), or the raw signals as a mapping of names to 7
            values each (``tau_J``, ``q``, ``q_d``, ``dq``, ``dq_d`` for the default
            ``features``), from which the channels are computed.
        contact : bool
            The contact flag of this sample.
        time : float, optional
            Time stamp in seconds; enables the checks for non-increasing stamps and gaps.

        Returns
        -------
        Decision or None
            The decision (or abstention) of the current contact if it came with this
            sample, else None. Never raises for bad samples (see the class docstring).
        """
        reason = self._read(sample)
        gap = 0
        if time is not None:
            reason, gap = self._check_time(time, reason)
        self.last_flag = reason or ("gap" if gap else None)
        if reason is not None:
            self._counts[reason] += 1
        if gap:
            self._counts["gap"] += 1
        contact = bool(contact)
        if contact:
            self._contact_run += 1
            if self._contact_run == self._stuck_after:
                self._stuck += 1
        else:
            self._contact_run = 0
        decision = None
        if reason is not None:
            if self.on_bad_sample == "skip":
                self._note_bad(reason, self._clock)
                return None
            np.copyto(self._row, self._last_good)
        if gap and self.on_bad_sample != "skip":
            decision = self._fill(gap)
        elif gap:
            self._note_bad("gap", self._clock)
        if reason is not None:
            self._note_bad(reason, self._clock)
        else:
            np.copyto(self._last_good, self._row)
        return self._advance(contact, rearm=True) or decision

    def _read(self, sample) -> str | None:
        """Write the sample's channels into ``_row``; the flag reason if it is bad."""
        row = self._row
        raw = isinstance(sample, Mapping)
        if raw:
            self._check_raw()
        try:
            if raw:
                self._read_raw(sample)
            else:
                sample = np.asarray(sample)
                if sample.shape != row.shape:
                    return "shape"
                np.copyto(row, sample)
        except (TypeError, ValueError, KeyError):
            return "shape"
        # 0 * x is NaN exactly when x is NaN or inf: one dot product checks the row
        return None if math.isfinite(row.dot(self._zeros)) else "nan"

    def _read_raw(self, sample) -> None:
        for i, name in enumerate(self.features):
            out = self._row[i * N_JOINTS : (i + 1) * N_JOINTS]
            if name in ERRORS:
                desired, measured = ERRORS[name]
                a, b = sample[desired], sample[measured]
            else:
                a, b = sample[name], None
            if np.shape(a) != (N_JOINTS,) or (b is not None and np.shape(b) != (N_JOINTS,)):
                raise ValueError(name)
            if b is None:
                np.copyto(out, a)
            else:
                np.subtract(a, b, out=out)

    def _check_raw(self) -> None:
        if N_JOINTS * len(self.features) != self.n_channels:
            raise ValueError(
                f"features={self.features} make {N_JOINTS * len(self.features)} channels, but "
                f"the classifier expects {self.n_channels}: raw samples need matching features"
            )

    def _check_time(self, time, reason):
        """(reason, missing samples) after checking the time stamp against the last one."""
        last = self._last_time
        try:
            time = float(time)
        except (TypeError, ValueError):
            time = math.nan
        if last is None:
            if not math.isfinite(time):
                return reason or "time", 0
            self._last_time = self._last_stamp = time
            return reason, 0
        steps = (time - last) * 1000.0 / self.period_ms
        if not steps >= 1.0 - self.time_tolerance:  # also NaN: a missing or bad stamp
            previous = self._last_stamp
            if math.isfinite(time):
                self._last_stamp = time
            if abs((time - previous) * 1000.0 / self.period_ms - 1.0) <= self.time_tolerance:
                # one period after the previous (flagged) stamp: the sample is on time; the
                # stream follows the new time base (after a repeated stamp, a clock that
                # went back) instead of flagging every later sample
                self._last_time = time
                return reason, 0
            if self.on_bad_sample != "skip":  # the sample takes the next slot on the grid
                self._last_time = last + self.period_ms / 1000.0
            return reason or "time", 0
        self._last_time = self._last_stamp = time
        if steps > 1.0 + self.time_tolerance:
            return reason, max(round(steps) - 1, 1) if math.isfinite(steps) else 1
        return reason, 0

    def _note_bad(self, reason: str, position: int) -> None:
        self._last_bad = position
        self._last_bad_reason = reason
        if self._state == _CLASSIFYING:
            self._flags.add(reason)

    def _fill(self, missing: int) -> Decision | None:
        """Fill a gap with copies of the last good sample (hold / abstain policies)."""
        decision = None
        fill = min(missing, self._max_fill)
        held = self._row.copy()  # once per gap, not per sample
        np.copyto(self._row, self._last_good)
        for _ in range(fill):
            self._note_bad("gap", self._clock)
            decision = self._advance(self._last_contact, rearm=False) or decision
        self._clock += missing - fill
        self._write = self._clock % self._capacity
        np.copyto(self._row, held)
        return decision

    def _advance(self, contact: bool, *, rearm: bool) -> Decision | None:
        """Put ``_row`` on the clock and run the state machine for this sample."""
        w = self._write
        np.copyto(self._slots[w], self._row)
        np.copyto(self._slots[w + self._capacity], self._row)
        position = self._clock
        self._clock += 1
        self._write = w + 1 if w + 1 < self._capacity else 0
        self._last_contact = contact
        state = self._state
        if state == _DECIDED:
            if rearm and not contact:
                self._state = _WAITING
            return None
        if state == _WAITING:
            if not contact:
                return None
            self._start(position)
        return self._classify() if self.rule is None else self._classify_cascade()

    def _start(self, onset: int) -> None:
        self._state = _CLASSIFYING
        self._onset = onset
        self._max_ms = 0.0
        self._flags = set()
        self._pending = 0
        for exit_ in self._exits:
            exit_.start(onset)
        if self._last_bad_reason is not None and self._last_bad >= onset + self._reach:
            self._flags.add(self._last_bad_reason)

    def _window(self, exit_: StreamExit) -> str | None:
        """Predict on ``exit_``'s window ending (exclusively) at its ``next_end`` and add
        it to its vote; the reason when the window cannot be predicted."""
        end = exit_.next_end
        exit_.next_end = end + exit_.stride
        exit_.n_seen += 1
        if end - exit_.length < 0:
            return "history"
        if self.on_bad_sample == "abstain" and self._last_bad >= end - exit_.length:
            return "bad sample in window"
        # the newest sample sits at _write - 1 + capacity in the doubled ring
        stop = self._write + self._capacity - (self._clock - end)
        np.copyto(exit_.input, exit_.views[stop])
        proba = exit_.backend(exit_.x)
        if not np.isfinite(proba).all():
            return "model output not finite"
        exit_.vote.add(proba)
        return None

    def _classify(self) -> Decision | None:
        """One classifier: predict the windows due and vote (early rules included)."""
        exit_ = self._exits[0]
        while self._state == _CLASSIFYING and exit_.next_end <= self._clock:
            started = _time.perf_counter()
            problem = self._window(exit_)
            if problem is not None:
                return self._finish(started, exit_, abstain=problem)
            if exit_.vote.decision[0] >= 0:
                return self._finish(started, exit_)
            self._account(started)
        return None

    def _classify_cascade(self) -> Decision | None:
        """A cascade: predict every exit's windows due, then resolve the completed exits
        in order with the rule (an exit with a problem abstains when evaluated)."""
        started = _time.perf_counter()
        predicted = False
        exits = self._exits
        for k in range(self._pending, len(exits)):
            exit_ = exits[k]
            while not exit_.complete and exit_.next_end <= self._clock:
                if exit_.problem is not None:  # its later windows are not predicted
                    exit_.next_end += exit_.stride
                    exit_.n_seen += 1
                    continue
                window_started = _time.perf_counter()
                exit_.problem = self._window(exit_)
                if exit_.problem is None:
                    self._log_time(window_started)
                    predicted = True
        while exits[self._pending].complete:  # the last exit always decides
            k = self._pending
            exit_ = exits[k]
            if exit_.problem is not None:
                return self._finish(started, exit_, abstain=exit_.problem)
            index = self.rule.resolve(exit_.vote.scores(0), k, len(exits))
            if index >= 0:
                return self._finish(started, exit_, index=index, exit_index=k)
            self._pending = k + 1
        if predicted:
            self._account(started, predicted=False)
        return None

    def compute_times_ms(self) -> np.ndarray:
        """Compute times (ms) of the predictions since the last call, oldest first (at most
        the latest :data:`COMPUTE_LOG`); the log is then emptied. :meth:`reset` keeps it."""
        n = min(self._logged, COMPUTE_LOG)
        start = self._logged - n
        times = np.roll(self._log, -(start % COMPUTE_LOG))[:n].copy()
        self._logged = 0
        return times

    def _log_time(self, started: float) -> float:
        """Log the compute time of one prediction (since ``started``); returns it (ms)."""
        elapsed = (_time.perf_counter() - started) * 1000.0
        self._log[self._logged % COMPUTE_LOG] = elapsed
        self._logged += 1
        return elapsed

    def _account(self, started: float, *, predicted: bool = True) -> float:
        if predicted:
            elapsed = self._log_time(started)
        else:
            elapsed = (_time.perf_counter() - started) * 1000.0
        self.last_compute_ms = elapsed
        if elapsed > self._max_ms:
            self._max_ms = elapsed
        return elapsed

    def _finish(self, started: float, exit_: StreamExit, abstain: str | None = None,
                index: int | None = None, exit_index: int | None = None) -> Decision:
        """The decision of ``exit_``'s vote (``index``: the class a cascade's rule chose
        on it, at exit ``exit_index``), or an abstention."""
        self._state = _DECIDED
        vote = exit_.vote
        if abstain is None:
            index = int(vote.decision[0]) if index is None else index
            label, proba, used = self.classes_[index], vote.scores(0), int(vote.n_used[0])
        else:
            index, label, proba, used = -1, None, None, vote.n
        # one classifier: the deciding prediction is logged here; a cascade logged each
        compute = self._account(started, predicted=abstain is None and self.rule is None)
        decided = self._clock - 1
        return Decision(
            label=label,
            class_index=index,
            proba=proba,
            n_predictions=used,
            latency_ms=(decided + 1 - self._onset) * self.period_ms + compute,
            compute_ms=compute,
            max_compute_ms=self._max_ms,
            onset_sample=self._onset,
            decided_sample=decided,
            flags=tuple(sorted(self._flags)),
            reason=abstain,
            exit=exit_index,
        )

    # -- replays ------------------------------------------------------------------------
    def replay(self, recording) -> list[Decision]:
        """Feed a :class:`~skcontact.datasets.Recording` sample by sample (after a reset).

        The channels are the recording's ``features`` (computed as
        :func:`~skcontact.datasets.extract_contacts` does), the flags its per-sample
        contact mask (:attr:`Recording.contact`), the time stamps its ``time``.

        Parameters
        ----------
        recording : Recording or mapping
            A recording, or a stream as :func:`~skcontact.deployment.read_stream_csv`
            reads it (``time``, ``contact`` and the signals as arrays; it may hold bad
            samples, which a Recording cannot).

        Returns
        -------
        list of Decision
            In time order; ``onset_sample`` is the onset's sample index in the recording
            (when no gap was filled), which matches ``extract_contacts(...).meta.onset_index``.
        """
        self._check_raw()
        if isinstance(recording, Mapping):
            channels = np.concatenate([feature_block(recording, f) for f in self.features], axis=1)
            contact, stamps = np.asarray(recording["contact"]), np.asarray(recording["time"])
        else:
            channels = np.concatenate([recording.feature(f) for f in self.features], axis=1)
            contact, stamps = recording.contact, recording.time
        self.reset()
        decisions = []
        for i in range(len(stamps)):
            decision = self.update(channels[i], contact[i], stamps[i])
            if decision is not None:
                decisions.append(decision)
        return decisions

    def replay_contacts(self, X) -> list[Decision]:
        """Feed contact segments one by one, the flag set from the onset index on.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_channels, n_timepoints)
            Contact segments as the classifier takes them (onset at the schedule's
            ``onset_index``).

        Returns
        -------
        list of Decision
            One per contact, in order.
        """
        X3 = self.spec.check_segments(X)
        # the segments must hold every voting window, as offline (clear error otherwise)
        for exit_ in self._exits:
            exit_.spec.schedule.check(X3.shape[-1], "the classifier's voting windows")
        onset = self._exits[0].spec.schedule.onset_index
        decisions = []
        for segment in X3:
            self.reset()
            for t in range(segment.shape[1]):
                decision = self.update(segment[:, t], t >= onset)
                if decision is not None:
                    decisions.append(decision)
                    break
        return decisions

