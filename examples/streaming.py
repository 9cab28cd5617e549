"""Run a fitted contact classifier in a 200 Hz loop, next to the robot controller.

Fits the paper's pipeline (with a small GRU) on fabricated contacts (see own_arrays.py),
then plays a robot: every 5 ms one sample (the 21 features tau_J, q_d - q, dq_d - dq) and
the contact sensor's flag go into a StreamingClassifier, which predicts every 3rd sample
after the onset, votes, and hands back a decision with its latency. One sample arrives as
NaN and a few go missing, as happens on a real bus; the loop flags them and carries on.
The online decisions are checked against the offline ContactClassifier.predict, then the
exact early stop shows how much earlier the same decisions come.

    python examples/streaming.py [--quick]
"""

import argparse

import numpy as np
from own_arrays import fabricate_contacts

from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
from skcontact.deployment import StreamingClassifier


def fastest_backend(clf, quick):
    """onnxruntime when installed (``pip install ".[export]"``), else TorchScript."""
    try:
        from skcontact.deployment import OnnxRuntimeBackend

        # the legacy exporter exports in well under a second; the default dynamo exporter
        # takes seconds but gives a slightly faster ConvTran
        return OnnxRuntimeBackend(clf, n_threads=1, dynamo=not quick), "onnxruntime"
    except ImportError:
        return "torchscript", "torchscript"


def robot(X, gap=200, seed=0):
    """The test contacts one after another, separated by free motion: yields
    (time, features, contact flag) every 5 ms, like a controller callback."""
    rng = np.random.default_rng(seed)
    t = 0
    for segment in X:
        for _ in range(gap):
            yield t * 0.005, rng.normal(scale=0.05, size=21), False
            t += 1
        for k in range(segment.shape[1]):
            yield t * 0.005, segment[:, k].astype(np.float64), k >= 40
            t += 1


def main(quick: bool = False):
    X, y, groups = fabricate_contacts()
    test = groups >= 14  # the last 6 recordings
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4),
        estimator=GRUClassifier(module__hidden_size=16, max_epochs=3 if quick else 30,
                                verbose=0),
        vote=MajorityVote(kind="hard", n_predictions=15),
        random_state=0,
    ).fit(X[~test], y[~test], groups=groups[~test])
    X_test, y_test = X[test], y[test]
    print(f"fitted on {(~test).sum()} contacts; offline decision latency "
          f"{clf.decision_latency_ms():.0f} ms + model time")

    backend, name = fastest_backend(clf, quick)
    stream = StreamingClassifier(clf, backend=backend, n_threads=1, on_bad_sample="hold")
    decisions = []
    for i, (time, features, contact) in enumerate(robot(X_test)):
        if i == 1150:  # 10 samples into the 4th contact: a corrupted message
            features = np.full(21, np.nan)
        if 2035 <= i < 2038:  # just before the 7th onset: three messages lost
            continue
        decision = stream.update(features, contact, time)
        if decision is not None:
            decisions.append(decision)
            truth = y_test[len(decisions) - 1]
            print(f"t={time:7.3f} s  {decision.label:<9} (truth {truth:<9}) after "
                  f"{decision.n_predictions} predictions, {decision.latency_ms:6.1f} ms after "
                  f"the onset; compute {decision.compute_ms:.3f} ms"
                  + (f"; flags {decision.flags}" if decision.flags else ""))
    times = stream.compute_times_ms()
    print(f"{len(decisions)} decisions, bad samples {stream.status['bad_samples']}; "
          f"compute per prediction ({name}, 1 thread): p50 {np.median(times):.3f} ms, p99 "
          f"{np.percentile(times, 99):.3f} ms")

    offline = clf.predict(X_test)
    clean = StreamingClassifier(clf, backend=backend).replay_contacts(X_test)
    same = [d.label for d in clean] == offline.tolist()
    print(f"online replay of the {len(X_test)} test contacts = offline predict: {same}; "
          f"accuracy {np.mean(offline == y_test):.2f}")

    clf.vote_.set_params(early_stop=True)  # voting learns nothing: change the rule in place
    labels, n_used, latency = clf.predict_with_latency(X_test)
    print(f"exact early stop: same decisions {bool(np.all(labels == offline))}, median "
          f"latency {np.median(latency):.0f} ms instead of {clf.decision_latency_ms():.0f} ms "
          f"({n_used.mean():.1f} predictions on average instead of 15)")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(allow_abbrev=False)
    parser.add_argument("--quick", action="store_true", help="3 epochs (smoke test)")
    main(parser.parse_args().quick)
