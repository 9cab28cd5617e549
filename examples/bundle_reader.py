"""Read a deployment bundle without skcontact: numpy, json, csv and onnxruntime only.

A bundle (skcontact.deployment.export_bundle, or skcontact export --model FILE --out DIR)
holds everything a runtime needs to decide as skcontact's StreamingClassifier does;
docs/bundle-schema.md defines it. This script is a second implementation of that page in
plain Python: it reads manifest.json (schema version 1 or 2), runs the ONNX model(s) with
onnxruntime, computes the channels from the robot-state columns of each golden stream,
keeps the ring buffer, the onset rule, the decision schedule, the vote (priority rule,
confidence, exact early stop), an exit cascade's exits and stopping rule (threshold and
recall guard), and the bad-sample policies (skip, hold, abstain), and checks that every
decision equals the golden one (onset and decision samples, label, predictions used,
abstention reason, a cascade's exit; probabilities within 1e-6). It exits with status 1
at the first difference.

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


class Exit:
    """One decision schedule (the bundle's, or one exit of a cascade): its windows, its
    vote and its ONNX session."""

    def __init__(self, schedule, vote, session, n_classes):
        self.length, self.offset = schedule["length"], schedule["offset"]
        self.step, self.n_windows = schedule["step"], schedule["n_windows"]
        self.vote = Vote(vote, n_classes)
        self.session = session
        self.start(0)

    def start(self, onset):
        self.next_end, self.n_seen, self.problem = onset + self.offset, 0, None
        self.vote.reset()


class Rule:
    """A cascade's stopping rule (the manifest's ``cascade``)."""

    def __init__(self, cascade):
        threshold = cascade["threshold"]
        self.threshold = math.inf if threshold is None else threshold
        self.guard, self.target = cascade["guard_threshold"], cascade["target_index"]

    def resolve(self, p, last):
        """The class exit p decides, -1 to go on (last: the last exit)."""
        label = int(np.argmax(p))
        if last:
            guarded = self.guard is not None and p[self.target] >= self.guard
            return self.target if guarded else label
        stops = p.max() >= self.threshold and (
            self.guard is None or label == self.target or p[self.target] < self.guard)
        return label if stops else -1


class Stream:
    """The stream state machine of the bundle: one sample at a time (the rules of
    StreamingClassifier's docstring, as docs/bundle-schema.md names them)."""

    def __init__(self, manifest, sessions, policy):
        bad = manifest["bad_samples"]
        self.period_ms = manifest["sampling"]["period_ms"]
        self.tolerance, self.policy = bad["time_tolerance"], policy
        self.classes = manifest["classes"]
        n_classes = len(self.classes)
        if manifest.get("decision", "vote") == "cascade":
            cascade = manifest["cascade"]
            self.rule = Rule(cascade)
            self.exits = [Exit(e["schedule"], e["vote"], s, n_classes)
                          for e, s in zip(cascade["exits"], sessions, strict=True)]
        else:
            self.rule = None
            self.exits = [Exit(manifest["schedule"], manifest["vote"], sessions[0], n_classes)]
        n_channels = manifest["channels"]["n_channels"]
        self.capacity = max(e.length + max(0, 1 - e.offset) for e in self.exits)
        self.max_fill = self.capacity + max(
            max(e.offset, 0) + (e.n_windows - 1) * e.step for e in self.exits) + 1
        self.reach = min(e.offset - e.length for e in self.exits)
        self.ring = np.zeros((2 * self.capacity, n_channels), dtype=np.float32)
        self.last_good = np.zeros(n_channels)
        self.pending = 0
        self.clock = self.write = 0
        self.state = "waiting"
        self.last_time, self.last_stamp = None, math.nan
        self.last_bad, self.last_bad_reason, self.last_contact = -1, None, False
        self.flags, self.onset = set(), 0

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
        return self.classify() if self.rule is None else self.classify_cascade()

    def start(self, onset):
        self.state, self.onset = "classifying", onset
        self.flags, self.pending = set(), 0
        for exit_ in self.exits:
            exit_.start(onset)
        if self.last_bad_reason is not None and self.last_bad >= onset + self.reach:
            self.flags.add(self.last_bad_reason)

    def window(self, exit_):
        """Predict exit_'s next window into its vote; the reason when it cannot be."""
        end = exit_.next_end
        exit_.next_end, exit_.n_seen = end + exit_.step, exit_.n_seen + 1
        if end - exit_.length < 0:
            return "history"
        if self.policy == "abstain" and self.last_bad >= end - exit_.length:
            return "bad sample in window"
        stop = self.write + self.capacity - (self.clock - end)
        window = np.ascontiguousarray(self.ring[stop - exit_.length : stop].T)[np.newaxis]
        proba = exit_.session.run(None, {"x": window})[0][0].astype(np.float64)
        if not np.isfinite(proba).all():
            return "model output not finite"
        exit_.vote.add(proba)
        return None

    def classify(self):
        """One classifier: a decision as soon as the vote decides."""
        exit_ = self.exits[0]
        while self.state == "classifying" and exit_.next_end <= self.clock:
            problem = self.window(exit_)
            if problem is not None:
                return self.finish(exit_, problem)
            if exit_.vote.decision >= 0:
                return self.finish(exit_, None)
        return None

    def classify_cascade(self):
        """A cascade: every exit's windows as their last sample arrives, then the rule on
        each completed exit in order (an exit with a problem abstains when evaluated)."""
        for exit_ in self.exits[self.pending:]:
            while exit_.n_seen < exit_.n_windows and exit_.next_end <= self.clock:
                if exit_.problem is not None:
                    exit_.next_end, exit_.n_seen = exit_.next_end + exit_.step, exit_.n_seen + 1
                else:
                    exit_.problem = self.window(exit_)
        while self.exits[self.pending].n_seen == self.exits[self.pending].n_windows:
            k = self.pending
            exit_ = self.exits[k]
            if exit_.problem is not None:
                return self.finish(exit_, exit_.problem)
            label = self.rule.resolve(exit_.vote.scores(exit_.vote.n), k == len(self.exits) - 1)
            if label >= 0:
                return self.finish(exit_, None, label, k)
            self.pending = k + 1
        return None

    def finish(self, exit_, reason, label_index=None, exit_index=None):
        self.state = "decided"
        vote = exit_.vote
        if reason is None:
            index = vote.decision if label_index is None else label_index
            label, proba, used = self.classes[index], vote.scores(vote.n_used), vote.n_used
        else:
            label, proba, used = None, None, vote.n
        decision = {"onset": self.onset, "decided": self.clock - 1, "label": label,
                    "n_predictions": used, "reason": reason, "proba": proba}
        if self.rule is not None:
            decision["exit"] = exit_index
        return decision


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
                 [float(v) for k, v in r.items() if k.startswith("p_")]),
             **({"exit": int(r["exit"]) if r["exit"] else None} if "exit" in r else {})}
            for r in rows]


def same(mine, golden):
    keys = ("onset", "decided", "label", "n_predictions", "reason", "exit")
    if any(mine.get(k) != golden.get(k) for k in keys):
        return False
    if golden["proba"] is None:
        return mine["proba"] is None
    return bool(np.abs(mine["proba"] - golden["proba"]).max() <= PROBABILITY_TOLERANCE)


def replay(folder, manifest, sessions, entry):
    """The reader's decisions on one golden entry, and whether they equal the golden."""
    channels, contact, time = read_stream(folder / entry["stream"],
                                          manifest["channels"]["definition"])
    stream = Stream(manifest, sessions, entry["policy"])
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
    if manifest["schema"] != "skcontact-bundle" or manifest["schema_version"] not in (1, 2):
        sys.exit(f"{args.bundle}: not a bundle of schema version 1 or 2")
    cascade = manifest.get("decision", "vote") == "cascade"
    models = ([e["model"] for e in manifest["cascade"]["exits"]] if cascade
              else [manifest["model"]])
    sessions = [onnxruntime.InferenceSession(str(args.bundle / model["onnx"]),
                                             providers=["CPUExecutionProvider"])
                for model in models]
    if cascade:
        rule = manifest["cascade"]
        print(f"bundle of {manifest['owner']}: classes {manifest['classes']}, exits at "
              f"{rule['exit_ms']} ms, threshold {rule['threshold']}, guard "
              f"{rule['guard_threshold']} on class {rule['target_index']}")
    else:
        vote = manifest["vote"]
        print(f"bundle of {manifest['owner']}: classes {manifest['classes']}, window "
              f"{manifest['schedule']['length']} samples at "
              f"{manifest['sampling']['rate_hz']:g} Hz, {vote['kind']} vote over "
              f"{vote['n_predictions']}, priority class {vote['priority_class']} "
              f"(threshold {vote['priority_threshold']})")
    entries, seen = [], set()
    for entry in manifest["golden"]:
        if not args.quick or entry["policy"] not in seen:
            entries.append(entry)
            seen.add(entry["policy"])
    for entry in entries:
        mine, golden, equal = replay(args.bundle, manifest, sessions, entry)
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
