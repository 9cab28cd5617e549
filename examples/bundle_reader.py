"""Read a deployment bundle without skcontact: numpy, json, csv and onnxruntime only.

A bundle (skcontact.deployment.export_bundle, or skcontact export --model FILE --out DIR)
holds everything a runtime needs to decide as skcontact's StreamingClassifier does;
docs/bundle-schema.md defines it. This script is a second implementation of that page in
plain Python: it reads manifest.json, runs model.onnx with onnxruntime, computes the
channels from the robot-state columns of each golden stream, keeps the ring buffer, the
onset rule, the decision schedule, the vote (priority rule, confidence, exact early stop)
and the bad-sample policies (skip, hold, abstain), and checks that every decision equals
the golden one (onset and decision samples, label, predictions used, abstention reason;
probabilities within 1e-6). It exits with status 1 at the first difference.

    python examples/bundle_reader.py BUNDLE [--quick]

--quick replays the first golden entry of each policy only. Bundles need a folder from
export_bundle: this example has no quick run of its own (tests/deployment/test_bundle.py runs it on
freshly exported bundles).
"""

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np
import onnxruntime

PROBABILITY_TOLERANCE = 1e-6


class Vote:
    """The sequential vote of one contact (the manifest's ``vote``)."""

    def __init__(self, spec, n_classes):
        self.spec, self.n_classes = spec, n_classes
        self.n_votes = spec["n_predictions"]
        self.reset()

    def reset(self):
        self.proba = np.zeros((self.n_votes, self.n_classes))
        self.counts = np.zeros(self.n_classes, dtype=np.int64)
        self.sums = np.zeros(self.n_classes)
        self.n, self.decision, self.n_used = 0, -1, 0

    def scores(self, used):
        if self.spec["kind"] == "soft":
            return self.proba[:used].mean(axis=0)
        votes = self.proba[:used].argmax(axis=1)
        return np.bincount(votes, minlength=self.n_classes) / used

    def add(self, p):
        self.proba[self.n] = p
        self.counts[int(np.argmax(p))] += 1
        self.sums += self.proba[self.n]
        self.n += 1
        choice = self.early_choice()
        if choice < 0 and self.n == self.n_votes:
            choice = int(np.argmax(self.scores(self.n)))
        if choice >= 0 and self.decision < 0:
            self.decision, self.n_used = choice, self.n

    def early_choice(self):
        spec, n = self.spec, self.n
        if n >= spec["min_predictions"]:
            posterior = self.sums / n
            priority = spec["priority_class"]
            if priority is not None and posterior[priority] >= spec["priority_threshold"]:
                return priority
            if spec["confidence"] is not None and posterior.max() >= spec["confidence"]:
                return int(np.argmax(posterior))
        remaining = self.n_votes - n
        if spec["early_stop"] and remaining > 0:
            if spec["kind"] == "hard":
                leader = int(np.argmax(self.counts))
                lead = self.counts[leader] - self.counts
                need = remaining + (np.arange(self.n_classes) < leader)
            else:
                leader = int(np.argmax(self.sums))
                lead = self.sums[leader] - self.sums
                need = remaining + 1e-9
            ahead = (lead >= need) if spec["kind"] == "hard" else (lead > need)
            ahead[leader] = True
            if ahead.all():
                return leader
        return -1


class Stream:
    """The stream state machine of the bundle: one sample at a time (the rules of
    StreamingClassifier's docstring, as docs/bundle-schema.md names them)."""

    def __init__(self, manifest, session, policy):
        schedule, bad = manifest["schedule"], manifest["bad_samples"]
        self.length, self.offset = schedule["length"], schedule["offset"]
        self.step, self.n_windows = schedule["step"], schedule["n_windows"]
        self.period_ms = manifest["sampling"]["period_ms"]
        self.tolerance, self.policy = bad["time_tolerance"], policy
        self.classes = manifest["classes"]
        self.session = session
        n_channels = manifest["channels"]["n_channels"]
        self.capacity = self.length + max(0, 1 - self.offset)
        self.max_fill = (self.capacity + max(self.offset, 0)
                         + (self.n_windows - 1) * self.step + 1)
        self.ring = np.zeros((2 * self.capacity, n_channels), dtype=np.float32)
        self.last_good = np.zeros(n_channels)
        self.vote = Vote(manifest["vote"], len(self.classes))
        self.clock = self.write = 0
        self.state = "waiting"
        self.last_time, self.last_stamp = None, math.nan
        self.last_bad, self.last_bad_reason, self.last_contact = -1, None, False
        self.flags, self.onset, self.next_end = set(), 0, 0

    def update(self, row, contact, time):
        reason = None if np.isfinite(row).all() else "nan"
        reason, gap = self.check_time(time, reason)
        decision = None
        if reason is not None:
            if self.policy == "skip":
                self.note_bad(reason, self.clock)
                return None
            row = self.last_good.copy()
        if gap and self.policy != "skip":
            decision = self.fill(gap)
        elif gap:
            self.note_bad("gap", self.clock)
        if reason is not None:
            self.note_bad(reason, self.clock)
        else:
            self.last_good = row.copy()
        return self.advance(row, contact, rearm=True) or decision

    def check_time(self, time, reason):
        last = self.last_time
        if last is None:
            if not math.isfinite(time):
                return reason or "time", 0
            self.last_time = self.last_stamp = time
            return reason, 0
        steps = (time - last) * 1000.0 / self.period_ms
        if not steps >= 1.0 - self.tolerance:
            previous = self.last_stamp
            if math.isfinite(time):
                self.last_stamp = time
            if abs((time - previous) * 1000.0 / self.period_ms - 1.0) <= self.tolerance:
                self.last_time = time
                return reason, 0
            if self.policy != "skip":
                self.last_time = last + self.period_ms / 1000.0
            return reason or "time", 0
        self.last_time = self.last_stamp = time
        if steps > 1.0 + self.tolerance:
            return reason, max(round(steps) - 1, 1) if math.isfinite(steps) else 1
        return reason, 0

    def note_bad(self, reason, position):
        self.last_bad, self.last_bad_reason = position, reason
        if self.state == "classifying":
            self.flags.add(reason)

    def fill(self, missing):
        decision = None
        fill = min(missing, self.max_fill)
        for _ in range(fill):
            self.note_bad("gap", self.clock)
            decision = self.advance(self.last_good, self.last_contact, rearm=False) or decision
        self.clock += missing - fill
        self.write = self.clock % self.capacity
        return decision

    def advance(self, row, contact, rearm):
        self.ring[self.write] = row
        self.ring[self.write + self.capacity] = row
        position = self.clock
        self.clock += 1
        self.write = (self.write + 1) % self.capacity
        self.last_contact = contact
        if self.state == "decided":
            if rearm and not contact:
                self.state = "waiting"
            return None
        if self.state == "waiting":
            if not contact:
                return None
            self.start(position)
        decision = None
        while self.state == "classifying" and self.next_end <= self.clock:
            decision = self.predict()
        return decision

    def start(self, onset):
        self.state, self.onset = "classifying", onset
        self.next_end = onset + self.offset
        self.flags = set()
        self.vote.reset()
        if self.last_bad_reason is not None and self.last_bad >= self.next_end - self.length:
            self.flags.add(self.last_bad_reason)

    def predict(self):
        end = self.next_end
        self.next_end = end + self.step
        if end - self.length < 0:
            return self.finish("history")
        if self.policy == "abstain" and self.last_bad >= end - self.length:
            return self.finish("bad sample in window")
        stop = self.write + self.capacity - (self.clock - end)
        window = np.ascontiguousarray(self.ring[stop - self.length : stop].T)[np.newaxis]
        proba = self.session.run(None, {"x": window})[0][0].astype(np.float64)
        if not np.isfinite(proba).all():
            return self.finish("model output not finite")
        self.vote.add(proba)
        return None if self.vote.decision < 0 else self.finish(None)

    def finish(self, reason):
        self.state = "decided"
        vote = self.vote
        if reason is None:
            label, proba, used = self.classes[vote.decision], vote.scores(vote.n_used), vote.n_used
        else:
            label, proba, used = None, None, vote.n
        return {"onset": self.onset, "decided": self.clock - 1, "label": label,
                "n_predictions": used, "reason": reason, "proba": proba}


def read_stream(path, definition):
    """(channels float64 (n, C), contact flags, time stamps) of a stream CSV."""
    with open(path, newline="") as file:
        rows = list(csv.reader(file))
    header, values = rows[0], np.array(rows[1:], dtype=np.float64)
    column = {name: i for i, name in enumerate(header)}
    channels = np.empty((len(values), len(definition)))
    for c, channel in enumerate(definition):
        channels[:, c] = values[:, column[f"{channel['plus']}_{channel['joint']}"]]
        if channel["minus"] is not None:
            channels[:, c] -= values[:, column[f"{channel['minus']}_{channel['joint']}"]]
    return channels, values[:, column["contact"]] == 1, values[:, column["time"]]


def read_decisions(path):
    with open(path, newline="") as file:
        rows = list(csv.DictReader(file))
    return [{"onset": int(r["onset"]), "decided": int(r["decided"]),
             "label": r["label"] or None, "n_predictions": int(r["n_predictions"]),
             "reason": r["reason"] or None,
             "proba": None if not r["label"] else np.array(
                 [float(v) for k, v in r.items() if k.startswith("p_")])} for r in rows]


def same(mine, golden):
    keys = ("onset", "decided", "label", "n_predictions", "reason")
    if any(mine[k] != golden[k] for k in keys):
        return False
    if golden["proba"] is None:
        return mine["proba"] is None
    return bool(np.abs(mine["proba"] - golden["proba"]).max() <= PROBABILITY_TOLERANCE)


def replay(folder, manifest, session, entry):
    """The reader's decisions on one golden entry, and whether they equal the golden."""
    channels, contact, time = read_stream(folder / entry["stream"],
                                          manifest["channels"]["definition"])
    stream = Stream(manifest, session, entry["policy"])
    mine = []
    for i in range(len(time)):
        decision = stream.update(channels[i], bool(contact[i]), float(time[i]))
        if decision is not None:
            mine.append(decision)
    golden = read_decisions(folder / entry["decisions"])
    equal = len(mine) == len(golden) and all(same(m, g) for m, g in zip(mine, golden, strict=True))
    return mine, golden, equal


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0],
                                     allow_abbrev=False)
    parser.add_argument("bundle", type=Path, help="the bundle's folder")
    parser.add_argument("--quick", action="store_true",
                        help="replay the first golden entry of each policy only")
    args = parser.parse_args(argv)
    manifest = json.loads((args.bundle / "manifest.json").read_text())
    if manifest["schema"] != "skcontact-bundle" or manifest["schema_version"] != 1:
        sys.exit(f"{args.bundle}: not a bundle of schema version 1")
    session = onnxruntime.InferenceSession(str(args.bundle / manifest["model"]["onnx"]),
                                           providers=["CPUExecutionProvider"])
    vote = manifest["vote"]
    print(f"bundle of {manifest['owner']}: classes {manifest['classes']}, window "
          f"{manifest['schedule']['length']} samples at {manifest['sampling']['rate_hz']:g} "
          f"Hz, {vote['kind']} vote over {vote['n_predictions']}, priority class "
          f"{vote['priority_class']} (threshold {vote['priority_threshold']})")
    entries, seen = [], set()
    for entry in manifest["golden"]:
        if not args.quick or entry["policy"] not in seen:
            entries.append(entry)
            seen.add(entry["policy"])
    for entry in entries:
        mine, golden, equal = replay(args.bundle, manifest, session, entry)
        abstained = sum(d["label"] is None for d in golden)
        print(f"{entry['stream']} ({entry['policy']}): {len(mine)} decisions, golden "
              f"{len(golden)} ({abstained} abstentions): {'equal' if equal else 'DIFFERENT'}")
        if not equal:
            for m, g in zip(mine, golden, strict=False):
                print(f"  mine {m}\n  gold {g}")
            sys.exit(1)
    print(f"all golden decisions reproduced: {len(entries)}/{len(manifest['golden'])} entries")


if __name__ == "__main__":
    main()
