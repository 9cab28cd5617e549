"""Replay recordings through the streaming classifier on a simulated 200 Hz clock.

SOURCE is a recording folder of the published raw layout (all_data.txt, true_label.csv,
meta.json), a data set root holding rawData/ and testData/ (--subset picks one), a ROS bag
(a ROS 1 .bag file or a ROS 2 bag folder, sqlite3 or MCAP; needs the ros extra), or a
split of the built-in simulated contact set, "train", "test" or "benchmark" (contact
segments, the contact flag set from the onset on). Samples are fed one at a time with
their own time stamps; every decision is printed with its latency, then a summary:
accuracy, decision-latency percentiles and per-prediction compute-time percentiles.
--out writes the decisions to a CSV file as well.

A bag is read with skcontact.datasets.read_rosbag: --state-topic names the robot-state
topic (franka_msgs FrankaState or FrankaRobotState), --contact-topic a std_msgs/Bool
contact sensor or --labels-csv a CSV of onsets (columns onset, optionally end and label),
--label what was touched in the run. The state is resampled to the model's rate; samples
inside gaps longer than --max-gap-ms are NaN, and decisions that read them carry the flag
"nan". Each decision line gives its time and its onset's, in seconds since the bag's first
state message.

The model is a fitted contact classifier (--model): a .skc file of skcontact.save (any
recommended configuration of skcontact.presets — a ContactClassifier, an
AugmentedClassifier, a SeedEnsemble, a ChannelScaler pipeline — or the best_model.skc of
``skcontact tune``; no pickle), or a file that is not one is read with joblib (a pickle:
load only your own files). Without --model, the paper's ConvTran pipeline
(ContactClassifier()'s configuration, skcontact.presets.paper_pipeline("convtran")) is first
fitted for at most --epochs epochs on the built-in training split. The vote options
override the model's voting rule (early decisions, see skcontact.MajorityVote).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from .quick import QUICK_EPOCHS, QUICK_NOTE, QUICK_RECORDINGS_PER_CLASS, quick_subset

#: Recordings of a raw data set that --quick replays.
QUICK_RAW_RECORDINGS = 3
DEFAULT_EPOCHS = 30


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..choices import BACKENDS, ON_BAD_SAMPLE

    parser.add_argument("source", help="recording folder, data set root, ROS bag (.bag file "
                                       "or ROS 2 bag folder), or a split of the built-in "
                                       "data set (train, test, benchmark)")
    parser.add_argument("--subset", default="testData",
                        help="subset of a data set root (rawData, testData, testData/online; "
                             "default testData)")
    parser.add_argument("--model", default=None,
                        help="fitted contact classifier (.skc of skcontact.save, else joblib); "
                             "default: fit the paper's ConvTran pipeline on the built-in "
                             "training split")
    parser.add_argument("--epochs", type=int, default=None,
                        help=f"epochs of that fallback fit (default {DEFAULT_EPOCHS}, --quick "
                             f"{QUICK_EPOCHS})")
    parser.add_argument("--backend", choices=BACKENDS, default=None,
                        help="inference backend (default auto: onnxruntime if installed, "
                             "else torch; the estimator's own for a model without a torch "
                             "module)")
    parser.add_argument("--threads", type=int, default=1, help="inference threads (default 1)")
    parser.add_argument("--on-bad-sample", choices=ON_BAD_SAMPLE, default="hold",
                        help="policy for NaN, malformed or late samples and gaps (default hold)")
    vote = parser.add_argument_group("vote (overrides the model's MajorityVote)")
    vote.add_argument("--n-predictions", type=int, default=None, help="N_p")
    vote.add_argument("--early-stop", action="store_true",
                      help="exact early stop: decide once the full vote cannot change")
    vote.add_argument("--confidence", type=float, default=None,
                      help="confidence early exit: decide once the running posterior "
                           "reaches this")
    vote.add_argument("--priority-class", default=None,
                      help="decide this class (e.g. human) once its posterior reaches "
                           "--priority-threshold")
    vote.add_argument("--priority-threshold", type=float, default=None)
    vote.add_argument("--min-predictions", type=int, default=None,
                      help="predictions before the confidence and priority rules may fire")
    bag = parser.add_argument_group("ROS bags (skcontact.datasets.read_rosbag)")
    bag.add_argument("--state-topic", default=None,
                     help="robot-state topic of the bag (required for a bag), e.g. "
                          "/franka_state_controller/franka_states")
    bag.add_argument("--contact-topic", default=None,
                     help="std_msgs/Bool topic, true while the contact sensor is pressed")
    bag.add_argument("--labels-csv", default=None,
                     help="instead of --contact-topic: CSV of contact onsets (columns onset, "
                          "optionally end and label; s since the first state message)")
    bag.add_argument("--label", default=None,
                     help="what the robot touched in the run (the truth), unless "
                          "--labels-csv gives it")
    bag.add_argument("--max-gap-ms", type=float, default=None,
                     help="longest interval between state messages to interpolate across "
                          "(default: read_rosbag's MAX_GAP_MS)")
    parser.add_argument("--out", default=None,
                        help="also write the decisions to this CSV file")
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bar while reading a bag")
    parser.add_argument("--quiet", action="store_true",
                        help="print the summary only (no progress bar)")
    parser.add_argument("--quick", action="store_true",
                        help=f"a smoke test: {QUICK_RAW_RECORDINGS} recordings, or the contacts "
                             f"of {QUICK_RECORDINGS_PER_CLASS} recordings per class, a "
                             f"{QUICK_EPOCHS}-epoch "
                             "fallback model")


def load_model(path):
    """A fitted contact classifier from a .skc file, else from a joblib pickle."""
    from ..deployment import load

    if not Path(path).is_file():
        raise ValueError(f"--model {path}: no such file")
    return load(path, allow_pickle=True)


def load_builtin(split):
    try:
        from ..datasets import load_panda_contacts
    except ImportError:
        raise ImportError(
            "the built-in data set (skcontact.datasets.load_panda_contacts) is not available "
            "in this installation; replay a recording folder and pass --model"
        ) from None
    return load_panda_contacts(split)


def fit_fallback(epochs, quick, quiet=False):
    """Fit the paper's ConvTran pipeline (``ContactClassifier()``'s configuration) on the
    built-in training split (no --model)."""
    from ..presets import paper_pipeline

    train = load_builtin("train")
    if quick:
        train = quick_subset(train)
    model = paper_pipeline("convtran", max_epochs=epochs, verbose=0 if quiet else 1)
    model.set_params(random_state=0)
    if not quiet:
        print(f"no --model: fitting the paper's ConvTran pipeline for at most {epochs} epochs "
              f"on {len(train)} built-in training contacts")
    started = time.perf_counter()
    model.fit(train.X, train.y, groups=train.groups)
    epochs_done = len(model.estimator_.history)
    print(f"model: the paper's ConvTran pipeline fitted for {epochs_done} epochs on "
          f"{len(train)} built-in training contacts in {time.perf_counter() - started:.1f} s")
    return model


def set_vote(spec, args) -> None:
    """The vote options applied to the deployment spec's vote (a ContactClassifier's
    ``vote_``)."""
    overrides = {
        "n_predictions": args.n_predictions,
        "confidence": args.confidence,
        "priority_class": args.priority_class,
        "priority_threshold": args.priority_threshold,
        "min_predictions": args.min_predictions,
    }
    overrides = {k: v for k, v in overrides.items() if v is not None}
    if args.early_stop:
        overrides["early_stop"] = True
    if overrides and spec.decision == "cascade":
        raise ValueError(f"--{next(iter(overrides)).replace('_', '-')}: the vote options set "
                         f"one classifier's vote; {spec.owner} decides by its exits and "
                         "their calibrated rule")
    if overrides:
        spec.vote.set_params(**overrides)
        spec.vote.check_rules(len(spec.classes), spec.classes)


def builtin_splits() -> tuple[str, ...]:
    """The split names of the built-in data set (``skcontact.datasets.load_panda_contacts``)."""
    from ..datasets.builtin import SPLITS

    return SPLITS


def recordings_of(source, subset):
    from ..datasets import read_dataset, read_recording

    folder = Path(source)
    if not folder.is_dir():
        raise ValueError(f"source {source!r} is neither a folder nor a built-in split "
                         f"{builtin_splits()}")
    if (folder / "all_data.txt").is_file():
        return [read_recording(folder)]
    return read_dataset(folder, subset)


def describe(decision, truth, where) -> str:
    label = "abstained" if decision.abstained else str(decision.label)
    mark = "" if decision.abstained else ("  ok" if decision.label == truth else "  WRONG")
    flags = f"  flags {','.join(decision.flags)}" if decision.flags else ""
    reason = f" ({decision.reason})" if decision.reason else ""
    reason += "" if decision.exit is None else f" exit {decision.exit}"
    return (f"{where}  truth {truth:<10} decided {label:<10}{reason} n={decision.n_predictions:>2}"
            f"  latency {decision.latency_ms:7.2f} ms  compute {decision.compute_ms:6.3f} ms"
            f"{flags}{mark}")


def is_bag_source(args) -> bool:
    """Whether SOURCE is to be read as a ROS bag (it looks like one, or --state-topic)."""
    from ..datasets import is_rosbag

    return args.state_topic is not None or is_rosbag(args.source)


def check_out(path):
    """--out as a Path whose folder exists (checked before anything runs), or None."""
    if path is None:
        return None
    path = Path(path)
    if not path.parent.is_dir():
        raise ValueError(f"--out {path}: folder {path.parent} does not exist")
    if path.is_dir():
        raise ValueError(f"--out {path}: is a folder, expected a CSV file name")
    return path


def read_bag(args, period_ms: float):
    """The bag as a recording at the model's rate, with one line about its resampling."""
    from ..datasets import MAX_GAP_MS, ResampleReport, read_rosbag, rosbag_topics

    if args.state_topic is None:
        topics = ", ".join(f"{t} ({m})" for t, m in rosbag_topics(args.source).items())
        raise ValueError(f"--state-topic is required for a bag; {args.source} has: {topics}")
    recording = read_rosbag(
        args.source, state_topic=args.state_topic, contact_topic=args.contact_topic,
        labels=args.labels_csv, label=args.label, sampling_rate=1000.0 / period_ms,
        max_gap_ms=MAX_GAP_MS if args.max_gap_ms is None else args.max_gap_ms,
        progress=not (args.quiet or args.no_progress),
    )
    print(f"bag {recording.source}: {ResampleReport.of(recording).summary()}; "
          f"{recording.sensor_time.size} contact rows; times in s since the first state "
          f"message (ROS time {recording.meta['time_origin_ns']} ns)")
    return recording


def load_sources(args):
    """(built-in contacts or None, recordings or None, model or None), in the order that
    reports a bad source before a bad model, and reads a bag at the model's rate."""
    from ..datasets import SAMPLING_RATE

    contacts = items = None
    bag = args.source not in builtin_splits() and is_bag_source(args)
    if args.source in builtin_splits():
        contacts = load_builtin(args.source)
    elif not bag:
        items = recordings_of(args.source, args.subset)
        if args.quick:
            items = items[:QUICK_RAW_RECORDINGS]
    model = load_model(args.model) if args.model else None
    if bag:
        from ..deployment import deployment_spec

        period_ms = (deployment_spec(model).period_ms if model is not None
                     else 1000.0 / SAMPLING_RATE)
        items = [read_bag(args, period_ms)]
    return contacts, items, model


def run(args) -> int:
    from ..deployment import StreamingClassifier, deployment_spec

    epochs = args.epochs if args.epochs is not None else (
        QUICK_EPOCHS if args.quick else DEFAULT_EPOCHS)
    if args.quick:
        print(QUICK_NOTE)
    out = check_out(args.out)
    contacts, items, model = load_sources(args)
    if model is None:
        model = fit_fallback(epochs, args.quick, args.quiet)
    spec = deployment_spec(model)
    set_vote(spec, args)
    stream = StreamingClassifier(spec, backend=args.backend or "auto", n_threads=args.threads,
                                 on_bad_sample=args.on_bad_sample)
    backends = stream.backend if spec.decision == "cascade" else (stream.backend,)
    backend = ", ".join(getattr(b, "name", "custom") for b in backends)
    if spec.decision == "cascade":
        rule = spec.rule
        plan = (f"exits at {', '.join(f'{ms:g}' for ms in spec.exit_ms)} ms, stopping "
                f"threshold {rule.threshold:.6g}, guard {rule.guard_threshold}")
    else:
        vote = spec.vote
        plan = (f"vote: {vote.kind}, N_p={vote.n_predictions}, early_stop={vote.early_stop}, "
                f"confidence={vote.confidence}, priority_class={vote.priority_class!r}")
    print(f"{plan}; model {spec.owner}, backend {backend}, {args.threads} thread(s); "
          f"on_bad_sample={args.on_bad_sample}")

    results, rows, compute, n_samples = [], [], [], 0
    started = time.perf_counter()
    if contacts is not None:
        if args.quick:
            contacts = quick_subset(contacts)
        X, y = contacts.X, contacts.y
        for i, decision in enumerate(stream.replay_contacts(X)):
            results.append((decision, y[i]))
            rows.append(decision_row(decision, y[i], args.source, i))
            if not args.quiet:
                print(describe(decision, y[i], f"contact {i:>3}"))
        n_samples = sum(d.decided_sample + 1 for d, _ in results)  # each stops at its decision
        compute.append(stream.compute_times_ms())
    else:
        for r, recording in enumerate(items):
            for decision in stream.replay(recording):
                results.append((decision, recording.label))
                rows.append(decision_row(decision, recording.label, recording.source, r,
                                         recording))
                if not args.quiet:
                    print(describe(decision, recording.label, where(decision, recording, r)))
            n_samples += recording.n_samples
            compute.append(stream.compute_times_ms())
    elapsed = time.perf_counter() - started
    print(summary(results, np.concatenate(compute), n_samples, elapsed, stream.period_ms))
    if out is not None:
        write_decisions(rows, out)
        print(f"decisions written to {out}")
    return 0


def where(decision, recording, r) -> str:
    """Where a decision of a recording lies: its onset's time, and for a bag its own."""
    onset = recording.time[decision.onset_sample]
    if "time_origin_ns" not in recording.meta:
        return f"recording {r:>3} t={onset:9.3f} s"
    decided = recording.time[min(decision.decided_sample, recording.n_samples - 1)]
    return f"t={decided:9.3f} s  onset {onset:9.3f} s"


#: Columns of the --out CSV: one row per decision.
DECISION_COLUMNS = (
    "source", "recording", "onset_time_s", "decision_time_s", "onset_ros_time_ns", "truth",
    "label", "n_predictions", "latency_ms", "compute_ms", "flags", "reason",
)  # fmt: skip


def decision_row(decision, truth, source, index, recording=None) -> tuple:
    """One --out row; the times only for decisions of a recording (not of a segment)."""
    onset = decided = ros = ""
    if recording is not None:
        onset = float(recording.time[decision.onset_sample])
        decided = float(recording.time[min(decision.decided_sample, recording.n_samples - 1)])
        if "time_origin_ns" in recording.meta:
            ros = recording.meta["time_origin_ns"] + round(onset * 1e9)
    label = "" if decision.abstained else decision.label
    return (source, index, onset, decided, ros, truth, label, decision.n_predictions,
            round(decision.latency_ms, 3), round(decision.compute_ms, 4),
            ";".join(decision.flags), decision.reason or "")


def write_decisions(rows, path) -> None:
    import csv

    from ..utils import atomic_write

    with atomic_write(path, "w") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(DECISION_COLUMNS)
        writer.writerows(rows)


def summary(results, compute, n_samples, elapsed, period_ms) -> str:
    decided = [(d, truth) for d, truth in results if not d.abstained]
    lines = []
    if decided:
        correct = sum(d.label == truth for d, truth in decided)
        lines.append(f"decisions: {len(results)} ({len(results) - len(decided)} abstained), "
                     f"accuracy {correct / len(decided):.3f} ({correct}/{len(decided)})")
        latency = np.array([d.latency_ms for d, _ in decided])
        used = np.array([d.n_predictions for d, _ in decided])
        lines.append("decision latency ms: p50 {:.1f}  p95 {:.1f}  max {:.1f}  (predictions "
                     "used: mean {:.1f})".format(*np.percentile(latency, [50, 95, 100]),
                                                used.mean()))
    else:
        lines.append(f"decisions: {len(results)}, none with a class")
    if compute.size:
        lines.append("compute per prediction ms: p50 {:.3f}  p99 {:.3f}  max {:.3f}  ({} "
                     "predictions)".format(*np.percentile(compute, [50, 99, 100]),
                                           compute.size))
    simulated = n_samples * period_ms / 1000.0
    rate = 1000.0 / period_ms
    lines.append(f"replayed {n_samples} samples ({simulated:.1f} s at {rate:g} Hz) in "
                 f"{elapsed:.1f} s ({simulated / max(elapsed, 1e-9):.0f}x real time)")
    return "\n".join(lines)
