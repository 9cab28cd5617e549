"""How fast :func:`skcontact.datasets.read_rosbag` reads bags, and what each step from a
bag to a deployed model costs.

``--part read``: a 60 s run published at 1 kHz with 0.1 ms of jitter (plausible smooth
signals, three presses) is written as a ROS 1 bag (FrankaState), a ROS 2 sqlite3 bag
(FrankaRobotState, flat and nested) and a ROS 2 MCAP bag (nested), each read
``--repeats`` times with its contact topic: the median time, state messages/s and, beside
it, rosbags' own iteration and deserialization of the same messages (the floor).

``--part pipeline``: the how-to "From a rosbag to a model" on simulated runs
(``--per-class`` per class, 4 contacts each, published at 1 kHz and written as ROS 2 MCAP
bags): read them, cut the contacts, train the MiniRocket soft-vote pipeline, calibrate its
confidence exit (3-fold grouped CV) and replay one bag with ``skcontact replay``.

The results go to ``benchmarks/results/rosbag.md``.

Run::

    python benchmarks/bench_rosbag.py                  # both parts, 3 repeats
    python benchmarks/bench_rosbag.py --part read --seconds 10 --repeats 1 --no-save
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from skcontact.datasets import STATE_LAYOUTS, ResampleReport, extract_contacts, read_rosbag
from skcontact.testing import as_published as publish
from skcontact.testing import write_rosbag

sys.path.insert(0, str(Path(__file__).parent))
from common import machine, plausible_recording, versions

RESULTS = Path(__file__).parent / "results" / "rosbag.md"
TOPIC = {s.name: s.topic for s in STATE_LAYOUTS}
#: (name, layout, storage, file name) of the bags of the read part.
BAGS = (
    ("ROS 1, FrankaState", "franka_ros", "sqlite3", "run.bag"),
    ("ROS 2 sqlite3, FrankaRobotState flat", "franka_ros2-flat", "sqlite3", "flat"),
    ("ROS 2 sqlite3, FrankaRobotState nested", "franka_ros2", "sqlite3", "nested"),
    ("ROS 2 MCAP, FrankaRobotState nested", "franka_ros2", "mcap", "mcap"),
)


def timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - start


def rosbags_alone(bag: Path, topic: str) -> int:
    """Iterate and deserialize the state topic with rosbags only; the messages read."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    with AnyReader([bag], default_typestore=get_typestore(Stores.LATEST)) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        n = 0
        for connection, _, raw in reader.messages(connections=connections):
            reader.deserialize(raw, connection.msgtype)
            n += 1
    return n


def size_of(path: Path) -> int:
    return path.stat().st_size if path.is_file() else sum(
        p.stat().st_size for p in path.iterdir())


def read_part(seconds: float, repeats: int, tmp: Path) -> list[tuple]:
    run = publish(plausible_recording(round(seconds * 200) + 1), rate=1000.0, jitter_ms=0.1)
    rows = []
    for name, layout, storage, file_name in BAGS:
        bag, write_s = timed(write_rosbag, run, tmp / file_name, layout=layout,
                             storage=storage)
        times, floor = [], []
        for _ in range(repeats):
            rec, read_s = timed(read_rosbag, bag, state_topic=TOPIC[layout],
                                contact_topic="/contact", label="human")
            times.append(read_s)
            n, alone_s = timed(rosbags_alone, bag, TOPIC[layout])
            floor.append(alone_s)
        report = ResampleReport.of(rec)
        median, base = statistics.median(times), statistics.median(floor)
        rows.append((name, f"{report.n_messages:,}", f"{size_of(bag) / 1e6:.0f} MB",
                     f"{write_s:.1f} s", f"{median:.2f} s",
                     ", ".join(f"{t:.2f}" for t in times),
                     f"{report.n_messages / median:,.0f}", f"{n / base:,.0f}"))
        print(rows[-1], flush=True)
    return rows


def pipeline_part(per_class: int, tmp: Path) -> list[tuple]:
    import joblib
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    from skcontact import ContactClassifier, ContactWindows, MajorityVote
    from skcontact.classifiers.convolution_based import MiniRocketClassifier
    from skcontact.cli import main
    from skcontact.evaluation import calibrate_confidence
    from skcontact.simulation import simulate_recordings

    runs, simulate_s = timed(simulate_recordings, per_class, random_state=0, n_jobs=2,
                             progress=False)
    start = time.perf_counter()
    bags = [write_rosbag(publish(r, random_state=i), tmp / f"run{i:02d}", layout="franka_ros2",
                         storage="mcap") for i, r in enumerate(runs)]
    write_s = time.perf_counter() - start
    seconds = sum(r.time[-1] - r.time[0] for r in runs)
    start = time.perf_counter()
    recordings = [read_rosbag(b, state_topic=TOPIC["franka_ros2"], contact_topic="/contact",
                              label=r.label) for b, r in zip(bags, runs, strict=True)]
    read_s = time.perf_counter() - start
    contacts, extract_s = timed(extract_contacts, recordings)
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4),
        estimator=MiniRocketClassifier(n_kernels=840, head=make_pipeline(
            StandardScaler(), LogisticRegression(max_iter=1000))),
        vote=MajorityVote(kind="soft", n_predictions=15), random_state=0)
    X, y, groups = contacts.X, contacts.y, contacts.groups
    found, calibrate_s = timed(calibrate_confidence, clf, X, y, groups, max_drop=0.02)
    _, fit_s = timed(clf.set_params(**found.vote_params()).fit, X, y, groups=groups)
    model = tmp / "model.joblib"
    joblib.dump(clf, model)
    argv = ["replay", str(bags[0]), "--model", str(model), "--backend", "estimator",
            "--state-topic", TOPIC["franka_ros2"], "--contact-topic", "/contact",
            "--label", runs[0].label, "--quiet"]
    with contextlib.redirect_stdout(io.StringIO()) as printed:
        status, replay_s = timed(main, argv)
    assert status == 0, printed.getvalue()
    n_messages = sum(ResampleReport.of(r).n_messages for r in recordings)
    return [
        ("simulate the runs (stands in for recording)",
         f"{len(runs)} runs, {seconds:.0f} s of robot time", f"{simulate_s:.1f} s"),
        ("write them as ROS 2 MCAP bags at 1 kHz", f"{n_messages:,} state messages",
         f"{write_s:.1f} s"),
        ("read: read_rosbag, contact topic included", f"{len(bags)} bags",
         f"{read_s:.1f} s ({read_s / len(bags):.2f} s a bag)"),
        ("label and cut: extract_contacts", f"{len(contacts)} contacts", f"{extract_s:.2f} s"),
        ("calibrate: calibrate_confidence(max_drop=0.02)", "3 fold fits",
         f"{calibrate_s:.1f} s (confidence {found.confidence})"),
        ("train: fit the chosen pipeline", f"{len(contacts)} contacts", f"{fit_s:.1f} s"),
        ("replay: skcontact replay BAG --quiet", f"{recordings[0].time[-1]:.1f} s bag",
         f"{replay_s:.1f} s"),
    ]


def table(header, rows) -> list[str]:
    return [f"| {' | '.join(header)} |", f"|{'---|' * len(header)}",
            *(f"| {' | '.join(map(str, row))} |" for row in rows)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--part", choices=("read", "pipeline", "all"), default="all")
    parser.add_argument("--seconds", type=float, default=60.0, help="bag length (read part)")
    parser.add_argument("--repeats", type=int, default=3, help="timed reads (median)")
    parser.add_argument("--per-class", type=int, default=5, help="runs per class (pipeline)")
    parser.add_argument("--no-save", action="store_true", help="do not write the results file")
    args = parser.parse_args()

    load_before = os.getloadavg()[0]
    text = []
    with tempfile.TemporaryDirectory() as tmp:
        if args.part in ("read", "all"):
            rows = read_part(args.seconds, args.repeats, Path(tmp) / "read")
            text += ["## Read speed", "",
                     f"A {args.seconds:g} s run published at 1 kHz (0.1 ms jitter) and its "
                     "contact topic; `read_rosbag` resamples it to 200 Hz. Median of "
                     f"{args.repeats} reads; *rosbags alone* iterates and deserializes the "
                     "same state messages and nothing else.", "",
                     *table(("bag", "state messages", "size", "write", "read_rosbag",
                             "all reads (s)", "messages/s", "rosbags alone, messages/s"),
                            rows), ""]
        if args.part in ("pipeline", "all"):
            (Path(tmp) / "pipeline").mkdir()
            rows = pipeline_part(args.per_class, Path(tmp) / "pipeline")
            text += ["## From a bag to a model", "",
                     "The steps of the how-to on simulated runs, each timed once (wall time).",
                     "", *table(("step", "what", "time"), rows), ""]
    load_after = os.getloadavg()[0]
    print("\n".join(text))
    if args.no_save:
        return
    header = [
        "# Reading ROS bags",
        "",
        f"`python benchmarks/bench_rosbag.py --part {args.part} --seconds {args.seconds:g} "
        f"--repeats {args.repeats} --per-class {args.per_class}` on one machine ({machine()}), "
        f"{versions('numpy', 'rosbags')}. "
        "The machine is shared: a load average above its CPU count means other work "
        f"competed for the CPUs (1-min load average {load_before:.2f} before, "
        f"{load_after:.2f} after).",
        "",
    ]
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text("\n".join(header + text))
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
