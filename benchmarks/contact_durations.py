"""Contact durations of the built-in simulated set, and whether the arm bounces.

Part 1 reads the shipped files (no MuJoCo): the duration of every sensor contact (kept and
dropped by the paper's labelling rules) per split and class, the short contacts (< 50 ms,
the sensor gap that ends a contact) and what the duration rule did with them. Part 2
(``--simulate``, needs MuJoCo, a few minutes on 2 cores) runs one pass against objects of
every class on every motion's training setups with the simulator as built, and variants
of it changed in memory (the simulator's files stay as they are): the aluminium profile's
engagement ramp and damping ratio, the damping taken for the contact's own mass
``1 / efc_diagA`` instead of the arm's, and the former model (data set version 2: that
mass and the former aluminium ranges), and measures the physical contact from the
object's 1 kHz normal force. Part 3 (``--plans``) runs every aluminium recording of the
forearm motions in the three plans (4 passes) as built and with a shorter ramp; part 4
(``--screen``) runs ``screen_setup`` on every catalogued placement::

    python benchmarks/contact_durations.py --simulate --plans --screen --n-jobs 2 \\
        --out benchmarks/results/contact_durations.md

Sections that a run does not compute are kept from the former results file, and so is
everything from its hand-written ``## Findings`` on.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from skcontact.datasets import load_panda_contacts
from skcontact.datasets.builtin import SEED, SPLITS

TITLE = "# Contact durations of the simulated set, and its bounces"
#: Heading of the hand-written part of the results file, which a rerun keeps, and the
#: starts of the simulated and screening parts' headings, which a rerun without
#: ``--simulate`` / ``--screen`` keeps.
FINDINGS = "## Findings"
SIMULATED = "## One pass"
SCREENED = "## Screening"
PLANS = "## Every forearm aluminium recording"
#: A sensor contact shorter than this is a bounce (the gap that ends a contact, s).
BOUNCE = 0.05
#: Simulated variants: name -> changes of the object's parameters (``object``: set,
#: ``by_label``: set for one class, ``scale``: multiply, ``ranges``: a class's parameter
#: drawn from another range, the same draw mapped onto it), and ``contact_mass``: the
#: contact's damping ratio taken for the mass ``1 / efc_diagA`` of the contact (about the
#: object's) instead of the arm's effective mass.
VARIANTS = {
    "as built": {},
    "aluminium engaging over 1 mm": {"by_label": {"aluminium": {"ramp": 1e-3}}},
    "aluminium engaging over 2 mm": {"by_label": {"aluminium": {"ramp": 2e-3}}},
    "aluminium engaging over 1.5-2.5 mm": {
        "ranges": {"aluminium": {"ramp": (1.5e-3, 2.5e-3)}}},
    "aluminium damping ratio 0.5": {"by_label": {"aluminium": {"damping_ratio": 0.5}}},
    "aluminium damping ratio 0.9": {"by_label": {"aluminium": {"damping_ratio": 0.9}}},
    "damping for the contact's mass 1 / efc_diagA": {"contact_mass": True},
    # the aluminium ranges of data set version 2, their ratio for 1 / efc_diagA
    "former model (data set version 2)": {
        "contact_mass": True,
        "ranges": {"aluminium": {"damping_ratio": (0.15, 0.45), "ramp": (2.0e-5, 2.0e-4)}}},
}
#: Variants also run on the other motions and against the other classes.
EVERYWHERE = ("as built", "former model (data set version 2)")
#: Variants run on every forearm-motion aluminium recording of the three plans (``--plans``).
PLANNED = ("as built", "aluminium engaging over 1.5-2.5 mm")


def sensor_contacts(split: str) -> pd.DataFrame:
    """Every sensor contact of a split's recordings: kept ones and dropped ones."""
    contacts = load_panda_contacts(split)
    motion = contacts.meta.groupby("recording")["motion"].first()
    columns = ["recording", "label", "contact", "start", "duration"]
    kept = contacts.meta[columns].assign(kept=True, reason="")
    dropped = contacts.dropped[[*columns, "reason"]].assign(kept=False)
    table = pd.concat([kept, dropped], ignore_index=True)
    table["motion"] = table["recording"].map(motion)
    table["split"] = split
    return table.sort_values(["recording", "contact"]).reset_index(drop=True)


def _quantiles(values) -> str:
    if len(values) == 0:
        return "–"
    q10, q50, q90 = np.quantile(values, [0.1, 0.5, 0.9])
    return f"{q50 * 1e3:.0f} [{q10 * 1e3:.0f}, {q90 * 1e3:.0f}]"


def duration_table(table: pd.DataFrame) -> str:
    """Markdown: per split and class, the kept and all sensor contacts' durations."""
    lines = [
        "| split | class | recordings | sensor contacts | of them < 50 ms | kept | kept < 50 ms "
        "| kept duration, ms: median [10 %, 90 %] | all sensor contacts, ms |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for (split, label), part in table.groupby(["split", "label"], sort=False):
        kept = part[part["kept"]]
        lines.append(
            f"| {split} | {label} | {part['recording'].nunique()} | {len(part)} "
            f"| {int((part['duration'] < BOUNCE).sum())} | {len(kept)} "
            f"| {int((kept['duration'] < BOUNCE).sum())} | {_quantiles(kept['duration'])} "
            f"| {_quantiles(part['duration'])} |"
        )
    return "\n".join(lines)


def bounce_table(table: pd.DataFrame) -> str:
    """Markdown: recordings with bounces, per split, class and motion, and what was kept."""
    lines = [
        "| split | class | motion | recordings | with a bounce | bounce is the reference "
        "| kept contacts: bounces / sustained | sustained dropped by the duration rule |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for (split, label, motion), part in table.groupby(["split", "label", "motion"], sort=False):
        per_recording = part.groupby("recording")
        bouncing = per_recording["duration"].min() < BOUNCE
        if not bouncing.any():
            continue
        reference_short = per_recording["duration"].first() < BOUNCE
        kept = part[part["kept"]]
        short = kept["duration"] < BOUNCE
        sustained_dropped = part[
            (~part["kept"]) & (part["duration"] >= BOUNCE)
            & part["reason"].str.startswith("duration")
        ]
        lines.append(
            f"| {split} | {label} | {motion} | {len(bouncing)} | {int(bouncing.sum())} "
            f"| {int(reference_short.sum())} | {int(short.sum())} / {int((~short).sum())} "
            f"| {len(sustained_dropped)} |"
        )
    if len(lines) == 2:
        return f"No recording has a sensor contact shorter than {BOUNCE * 1e3:.0f} ms."
    return "\n".join(lines)


# ------------------------------------------------------------------------ simulation


def _redrawn(obj, ranges: dict) -> dict:
    """The parameters the same draw gives from other ranges (name -> (low, high))."""
    from skcontact.simulation import PARAMETER_RANGES

    values = {}
    for name, (low, high) in ranges.items():
        now_low, now_high, _ = PARAMETER_RANGES[obj.label][name]
        u = (getattr(obj, name) - now_low) / (now_high - now_low)
        values[name] = low + u * (high - low)
    return values


def run_variant(variant, motion: str, setup: str, seed: int, label: str = "aluminium",
                n_passes: int = 1):
    """Scenario and recording of ``n_passes`` passes against an object under a variant (a
    name of :data:`VARIANTS` or such a dict of changes)."""
    from skcontact.simulation import make_scenario, run_scenario

    change = VARIANTS[variant] if isinstance(variant, str) else variant
    scenario = make_scenario(motion, setup, label, random_state=seed, n_passes=n_passes)
    values = _redrawn(scenario.obj, change.get("ranges", {}).get(label, {}))
    values.update(change.get("object", {}))
    values.update(change.get("by_label", {}).get(label, {}))
    for name, factor in change.get("scale", {}).items():
        values[name] = getattr(scenario.obj, name) * factor
    if change.get("contact_mass"):
        # 2 zeta sqrt(k / efc_diagA) instead of 2 zeta sqrt(k m_arm)
        masses = effective_masses(scenario)
        ratio = values.get("damping_ratio", scenario.obj.damping_ratio)
        values["damping_ratio"] = ratio * np.sqrt(masses["contact_mass_kg"]
                                                  / masses["arm_mass_kg"])
    scenario = replace(scenario, obj=replace(scenario.obj, **values))
    return scenario, run_scenario(scenario)


def effective_masses(scenario) -> dict:
    """Effective masses at a scenario's planned contact, along the contact normal (kg).

    ``contact_mass``: ``1 / efc_diagA`` of the contact in the simulated (elastic-joint)
    model, MuJoCo's normalisation of the contact: the reduced mass of the object on its
    mount and the arm's link side, about the object's own mass (it is the lighter).
    ``arm_mass``: the arm's links and rotors moving together (the rigid-joint model, rotor
    inertia as armature), what a contact lasting tens of milliseconds stops, and what the
    simulator's damping ratios refer to (``skcontact.simulation.arm_effective_mass``).
    """
    import mujoco

    from skcontact.simulation import (
        MOTIONS,
        arm_effective_mass,
        extent_function,
        objects,
        panda,
        place,
    )

    motion = MOTIONS[scenario.motion]
    placement = place(motion, scenario.setup, extent_function(scenario.obj))
    q = motion.path(min(scenario.setup.phase + 0.01, 1.0))
    xml = panda.scene_xml(objects.object_xml(scenario.obj, placement.pos, placement.quat))
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[:7] = q
    mujoco.mj_forward(model, data)
    surface = model.geom("object_surface").id
    diag = getattr(data, "efc_diagA", None)
    diag = data.efc_diagApprox if diag is None else diag
    diag_a = next(float(diag[c.efc_address]) for c in data.contact[: data.ncon]
                  if surface in (c.geom1, c.geom2) and c.efc_address >= 0)
    return {"contact_mass_kg": 1 / diag_a,
            "arm_mass_kg": arm_effective_mass(q, scenario.setup.geom, placement.point,
                                              placement.normal)}


def normal_speed(scenario, rec) -> np.ndarray:
    """Speed of the planned contact point along the contact normal at 200 Hz (m/s)."""
    import mujoco

    from skcontact.simulation import panda

    arm = mujoco.MjModel.from_xml_string(panda.scene_xml(elastic=False))
    data = mujoco.MjData(arm)
    placement = rec.meta["scenario"]["placement"]
    normal = np.asarray(placement["normal"])
    gid = arm.geom(scenario.setup.geom).id
    half = float(arm.geom_size[gid, 1])
    heights = []
    for q in rec.q:
        data.qpos[:7] = q
        mujoco.mj_kinematics(arm, data)
        axis = data.geom_xmat[gid].reshape(3, 3)[:, 2]
        point = data.geom_xpos[gid] + (2 * scenario.setup.along - 1) * half * axis
        heights.append(point @ normal)
    return np.gradient(np.asarray(heights), rec.time)


def impact(scenario, rec) -> dict:
    """The first physical impact of a pass, from the object's 1 kHz normal force.

    ``flight``: the longest time the arm stays clear of the object within 300 ms of the
    first touch; ``restitution``: the
    contact point's speed away from the object after the impact over its speed into it
    before; ``pulse_mass``: the mass that a half-sine pulse of the impact's duration
    implies on the contact and mount springs in series (only where the arm leaves).
    """
    force = np.asarray(rec.meta["contact_force"])
    touching = np.flatnonzero(force > 0)
    breaks = np.flatnonzero(np.diff(touching) > 1)
    ends = np.r_[touching[breaks], touching[-1]]
    starts = np.r_[touching[0], touching[breaks + 1]]
    duration = (ends[0] - starts[0] + 1) * 1e-3
    # the longest time clear of the object within 300 ms of the first touch
    soon = starts < starts[0] + 300
    gaps = starts[1:][soon[1:]] - ends[:-1][soon[1:]] - 1
    flight = float(gaps.max()) * 1e-3 if gaps.size else 0.0
    touch = int(np.searchsorted(rec.time, (starts[0] + 1) * 1e-3))
    speed = normal_speed(scenario, rec)
    before = speed[touch - 3 : touch - 1].mean()
    after = speed[touch : touch + 12].min()  # the next 60 ms
    obj = scenario.obj
    series = 1 / (1 / obj.stiffness + 1 / obj.mount_stiffness)
    return {
        "sensor_contacts": len(rec.meta["contacts"]),
        "first_impact_s": duration,
        "flight_s": flight,
        "peak_force_n": float(force[starts[0] : ends[0] + 1].max()),
        "approach_speed": float(before),
        "restitution": max(0.0, float(-after / before)),
        "pulse_mass_kg": series * (duration / np.pi) ** 2 if flight > 0 else float("nan"),
        "object_mass_kg": obj.mass,
        **effective_masses(scenario),
    }


def one_pass(variant, motion: str, setup: str, seed: int, label: str = "aluminium") -> dict:
    """:func:`impact` of one pass under a variant, with what was run (``diverged``: the
    simulator raised its divergence error)."""
    name = variant if isinstance(variant, str) else repr(variant)
    row = {"variant": name, "label": label, "motion": motion, "setup": setup, "seed": seed}
    try:
        scenario, rec = run_variant(variant, motion, setup, seed, label)
    except RuntimeError as error:
        if "diverged" not in str(error):
            raise
        return {**row, "diverged": True}
    return {**row, "diverged": False, **impact(scenario, rec)}


#: Motions whose contacts bounced in data set version 2 (the forearm hits the object), and
#: the others.
FOREARM, OTHERS = ("a2", "c3"), ("a4", "b11", "c4")


def simulate(n_seeds: int, n_jobs: int) -> pd.DataFrame:
    """Every variant against the aluminium profile on the forearm motions' training setups;
    :data:`EVERYWHERE` on the other motions too and against the other classes (``n_seeds``
    objects per setup and class, another on every setup)."""
    from joblib import Parallel, delayed

    from skcontact.simulation import MOTIONS, catalogue

    # another object on every setup: seed = motion, setup and draw (the aluminium seeds,
    # and the first of the other classes', are those of the version-2 measurement)
    jobs = [
        (variant, motion, setup, 100 * m + n_seeds * j + k, "aluminium")
        for variant in VARIANTS
        for m, motion in enumerate(MOTIONS)
        if variant in EVERYWHERE or motion in FOREARM
        for j, setup in enumerate(catalogue(motion, "train"))
        for k in range(n_seeds)
    ]
    jobs += [
        (variant, motion, setup, 100 * m + j + 1000 * k, label)
        for variant in EVERYWHERE
        for label in ("human", "pvc")
        for m, motion in enumerate(MOTIONS)
        for j, setup in enumerate(catalogue(motion, "train"))
        for k in range(n_seeds)
    ]
    rows = Parallel(n_jobs=n_jobs)(delayed(one_pass)(*job) for job in jobs)
    runs = pd.DataFrame(rows)
    runs["motions"] = np.where(runs["motion"].isin(FOREARM), ", ".join(FOREARM),
                               ", ".join(OTHERS))
    return runs


def _flights(rec) -> np.ndarray:
    """Every time the arm is clear of the object between two touches within 300 ms (s)."""
    force = np.asarray(rec.meta["contact_force"])
    gaps = np.diff(np.flatnonzero(force > 0)) - 1
    return gaps[(gaps > 0) & (gaps < 300)] * 1e-3


def _planned_one(variant, split: str, recording: int, spec: dict) -> dict:
    _, rec = run_variant(variant, spec["motion"], spec["setup"], spec["random_state"],
                         spec["label"], n_passes=4)
    flights = _flights(rec)
    return {"variant": variant, "split": split, "recording": recording,
            "motion": spec["motion"], "sensor_contacts": len(rec.meta["contacts"]),
            "shortest_s": min(c["duration"] for c in rec.meta["contacts"]),
            "flights_over_30ms": int((flights > 0.03).sum()),
            "longest_flight_s": float(flights.max()) if flights.size else 0.0}


def planned(n_jobs: int) -> pd.DataFrame:
    """:data:`PLANNED` on every aluminium recording of the forearm motions in the three
    plans (4 passes each, the recordings' own seeds)."""
    from joblib import Parallel, delayed

    from skcontact.simulation import plan_split

    jobs = [(variant, split, i, spec) for variant in PLANNED for split in SPLITS
            for i, spec in enumerate(plan_split(split, SEED))
            if spec["motion"] in FOREARM and spec["label"] == "aluminium"]
    return pd.DataFrame(Parallel(n_jobs=n_jobs)(delayed(_planned_one)(*job) for job in jobs))


def planned_table(rows: pd.DataFrame) -> str:
    """Markdown: per variant and split, recordings whose passes split, and the flights."""
    lines = [
        "| variant | split | recordings | with > 4 sensor contacts | shortest sensor contact, "
        "ms | passes with a flight > 30 ms | longest flight, ms |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for (variant, split), part in rows.groupby(["variant", "split"], sort=False):
        lines.append(
            f"| {variant} | {split} | {len(part)} | {int((part['sensor_contacts'] > 4).sum())} "
            f"| {part['shortest_s'].min() * 1e3:.0f} | {int(part['flights_over_30ms'].sum())} "
            f"| {part['longest_flight_s'].max() * 1e3:.0f} |"
        )
    return "\n".join(lines)


def _screen_one(motion: str, split: str, name: str) -> dict:
    from skcontact.simulation import catalogue, screen_setup

    return {"motion": motion, "split": split, "setup": name,
            "accepted": bool(screen_setup(motion, catalogue(motion, split)[name]))}


def screen(n_jobs: int) -> pd.DataFrame:
    """``screen_setup`` (one pass against 2 PVC tubes and 2 aluminium profiles, each one
    clean sensor contact of 0.1 s or more) on every catalogued placement."""
    from joblib import Parallel, delayed

    from skcontact.simulation import CATALOGUE, MOTIONS, catalogue

    jobs = [(motion, split, name) for split in CATALOGUE for motion in MOTIONS
            for name in catalogue(motion, split)]
    return pd.DataFrame(Parallel(n_jobs=n_jobs)(delayed(_screen_one)(*job) for job in jobs))


def screen_table(screened: pd.DataFrame) -> str:
    """Markdown: accepted placements per motion and split."""
    splits = list(dict.fromkeys(screened["split"]))
    lines = ["| motion | " + " | ".join(splits) + " |",
             "| --- |" + " --- |" * len(splits)]
    for motion, part in screened.groupby("motion", sort=False):
        cells = []
        for split in splits:
            accepted = part.loc[part["split"] == split, "accepted"]
            cells.append(f"{int(accepted.sum())} of {len(accepted)}")
        lines.append(f"| {motion} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def simulation_table(runs: pd.DataFrame) -> str:
    """Markdown: per variant, how often a pass bounces, and how the impact looks."""
    lines = [
        "| variant | object | motions | passes | diverged | > 1 sensor contact "
        "| arm leaves > 50 ms | arm leaves at all "
        "| longest flight, ms: median [10 %, 90 %] (max) "
        "| restitution at the contact point | first impact, ms | peak force, N: median (max) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    groups = runs.groupby(["variant", "label", "motions"], sort=False)
    for (variant, label, motions), every in groups:
        part = every[~every["diverged"].astype(bool)]
        flights = part["flight_s"]
        lines.append(
            f"| {variant} | {label} | {motions} | {len(every)} | {len(every) - len(part)} "
            f"| {int((part['sensor_contacts'] > 1).sum())} "
            f"| {int((flights > BOUNCE).sum())} | {int((flights > 0).sum())} "
            f"| {_quantiles(flights)} ({flights.max() * 1e3:.0f}) "
            f"| {_ratio_quantiles(part['restitution'])} "
            f"| {_quantiles(part['first_impact_s'][flights > 0])} "
            f"| {part['peak_force_n'].median():.0f} ({part['peak_force_n'].max():.0f}) |"
        )
    return "\n".join(lines)


def mass_table(runs: pd.DataFrame) -> str:
    """Markdown: the masses at the contact, as built, per motion."""
    built = runs[(runs["variant"] == "as built") & (runs["label"] == "aluminium")]
    lines = [
        "| motion | contact's mass 1 / efc_diagA, kg | object's mass, kg "
        "| arm's mass (links and rotors), kg | mass the impact pulse implies, kg "
        "| approach speed, m/s |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for motion, part in built.groupby("motion"):
        lines.append(
            f"| {motion} | {_ratio_quantiles(part['contact_mass_kg'])} "
            f"| {_ratio_quantiles(part['object_mass_kg'])} "
            f"| {_ratio_quantiles(part['arm_mass_kg'], 1)} "
            f"| {_ratio_quantiles(part['pulse_mass_kg'].dropna(), 1)} "
            f"| {_ratio_quantiles(part['approach_speed'])} |"
        )
    return "\n".join(lines)


def _ratio_quantiles(values, digits=2) -> str:
    if len(values) == 0:
        return "–"
    q10, q50, q90 = np.quantile(values, [0.1, 0.5, 0.9])
    return f"{q50:.{digits}f} [{q10:.{digits}f}, {q90:.{digits}f}]"


def _kept_sections(old: str) -> dict:
    """The former file's generated sections (above its findings), by heading."""
    head = old.split("\n" + FINDINGS, 1)[0]
    sections = {}
    for chunk in ("\n" + head).split("\n## ")[1:]:
        heading = "## " + chunk.splitlines()[0]
        sections[heading] = "## " + chunk.rstrip()
    return sections


def _previous(sections: dict, prefix: str) -> list[str]:
    return [text for heading, text in sections.items() if heading.startswith(prefix)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--out", default="benchmarks/results/contact_durations.md")
    parser.add_argument("--simulate", action="store_true",
                        help="run the simulated variants too (needs MuJoCo)")
    parser.add_argument("--plans", action="store_true",
                        help="run the forearm aluminium recordings of the plans (needs MuJoCo)")
    parser.add_argument("--screen", action="store_true",
                        help="screen every catalogued placement (needs MuJoCo)")
    parser.add_argument("--n-seeds", type=int, default=3,
                        help="objects per setup, class and variant")
    parser.add_argument("--n-jobs", type=int, default=-1)
    parser.add_argument("--runs", default=None, help="also write the simulated passes (CSV)")
    args = parser.parse_args(argv)
    table = pd.concat([sensor_contacts(split) for split in SPLITS], ignore_index=True)
    table = table.sort_values(["split", "label", "motion", "recording", "contact"],
                              key=lambda c: c.map(SPLITS.index) if c.name == "split" else c)
    parts = ["## Sensor contacts per split and class", duration_table(table),
             "## Recordings with bounces", bounce_table(table)]
    out = Path(args.out)
    old = _kept_sections(out.read_text(encoding="utf-8")) if out.exists() else {}
    if args.simulate:
        start = time.perf_counter()
        runs = simulate(args.n_seeds, args.n_jobs)
        if args.runs:
            runs.to_csv(args.runs, index=False)
        parts += [
            f"{SIMULATED} against an object on the training setups "
            f"({args.n_seeds} objects per setup and class; "
            f"{time.perf_counter() - start:.0f} s)",
            simulation_table(runs),
            "Masses at the contact (aluminium, as built; median [10 %, 90 %]):",
            mass_table(runs[~runs["diverged"].astype(bool)]),
        ]
    else:  # keep the simulated tables of a former run
        parts += _previous(old, SIMULATED)
    if args.plans:
        start = time.perf_counter()
        rows = planned(args.n_jobs)
        parts += [f"{PLANS} of the three plans, 4 passes, the recordings' own seeds "
                  f"({time.perf_counter() - start:.0f} s)", planned_table(rows)]
    else:
        parts += _previous(old, PLANS)
    if args.screen:
        start = time.perf_counter()
        screened = screen(args.n_jobs)
        parts += [f"{SCREENED}: accepted placements per motion and split "
                  f"({time.perf_counter() - start:.0f} s)", screen_table(screened)]
    else:
        parts += _previous(old, SCREENED)
    text = f"{TITLE}\n\n" + "\n\n".join(parts) + "\n"
    # the findings (and the record before the fix) are written by hand below: keep them
    previous = out.read_text(encoding="utf-8") if out.exists() else ""
    if "\n" + FINDINGS in previous:
        text += "\n" + FINDINGS + previous.split("\n" + FINDINGS, 1)[1]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
