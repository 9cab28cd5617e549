"""Contact durations of the built-in simulated set, and where its short bounces come from.

Part 1 reads the shipped files (no MuJoCo): the duration of every sensor contact (kept and
dropped by the paper's labelling rules) per split and class, the short contacts (< 50 ms,
the sensor gap that ends a contact) and what the duration rule did with them. Part 2
(``--simulate``, needs MuJoCo, about 2-3 minutes on 2 cores) re-runs one pass against the
aluminium profile on the forearm motions, where the bounces are, with the simulator as
built and with parameters changed in memory (the simulator's files stay as they are; as
built and the candidate fix also on the other motions and classes), and measures the
physical contact from the object's 1 kHz normal force::

    python benchmarks/contact_durations.py --simulate --n-jobs 2 \\
        --out benchmarks/results/contact_durations.md
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from skcontact.datasets import load_panda_contacts
from skcontact.datasets.builtin import SPLITS

TITLE = "# Contact durations of the simulated set, and its bounces"
#: Heading of the hand-written part of the results file, which a rerun keeps, and the
#: start of the simulated part's heading, which a rerun without ``--simulate`` keeps.
FINDINGS = "## Findings"
SIMULATED = "## One pass"
#: A sensor contact shorter than this is a bounce (the gap that ends a contact, s).
BOUNCE = 0.05
#: Simulated variants: name -> changes of the object's parameters (``object``: set,
#: ``by_label``: set for one class, ``scale``: multiply), of the joint springs' damping
#: ratio (``spring``, as built 0.2), of the controller's torque rate limit (``rate``, Nm per
#: ms, as built 1: Franka's example controllers), and ``arm_contact`` / ``arm_mount``: the
#: contact's / mount's damping ratio taken relative to the arm's effective mass.
VARIANTS = {
    "as built": {},
    "contact damping ratio x3": {"scale": {"damping_ratio": 3.0}},
    "contact damping ratio x6": {"scale": {"damping_ratio": 6.0}},
    "mount damping ratio 0.3": {"object": {"mount_damping_ratio": 0.3}},
    "joint spring damping ratio 1.0": {"spring": 1.0},
    "no torque rate limit": {"rate": 1e9},
    "contact damping scaled with the arm's mass": {"arm_contact": True},
    "contact and mount damping scaled with the arm's mass": {"arm_contact": True,
                                                             "arm_mount": True},
    "scaled with the arm's mass, aluminium 0.7": {
        "arm_contact": True, "by_label": {"aluminium": {"damping_ratio": 0.7}}},
    "scaled with the arm's mass, aluminium 0.7 engaging over 2 mm": {
        "arm_contact": True,
        "by_label": {"aluminium": {"damping_ratio": 0.7, "ramp": 2e-3}}},
}
#: The candidate fix, also run on the other motions and classes as a control.
FIX = "scaled with the arm's mass, aluminium 0.7 engaging over 2 mm"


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
    return "\n".join(lines)


# ------------------------------------------------------------------------ simulation


def run_variant(variant, motion: str, setup: str, seed: int, label: str = "aluminium"):
    """Scenario and recording of one pass against an object under a variant (a name of
    :data:`VARIANTS` or such a dict of changes)."""
    from functools import partial

    import skcontact.simulation.simulate as simulate
    from skcontact.simulation import make_scenario, objects, panda, run_scenario
    from skcontact.simulation.controller import JointImpedanceController

    change = VARIANTS[variant] if isinstance(variant, str) else variant
    scenario = make_scenario(motion, setup, label, random_state=seed, n_passes=1)
    values = {**change.get("object", {}), **change.get("by_label", {}).get(label, {})}
    for name, factor in change.get("scale", {}).items():
        values[name] = getattr(scenario.obj, name) * factor
    if change.get("arm_contact") or change.get("arm_mount"):
        # c = 2 zeta sqrt(k m_arm) instead of 2 zeta sqrt(k / efc_diagA) (contact) and
        # 2 zeta sqrt(k m_object) (mount)
        arm = effective_masses(scenario)["arm_mass_kg"]
        contact = effective_masses(scenario)["contact_mass_kg"]
        ratio = values.get("damping_ratio", scenario.obj.damping_ratio)
        if change.get("arm_contact"):
            values["damping_ratio"] = ratio * np.sqrt(arm / contact)
        if change.get("arm_mount"):
            mount = values.get("mount_damping_ratio", scenario.obj.mount_damping_ratio)
            values["mount_damping_ratio"] = mount * np.sqrt(arm / scenario.obj.mass)
    scenario = replace(scenario, obj=replace(scenario.obj, **values))
    saved = panda.JOINT_SPRING_DAMPING, simulate.JointImpedanceController
    saved_start = dict(objects.D_MIN_RATIO)
    objects.D_MIN_RATIO.update(change.get("engage_from", {}))
    if "spring" in change:
        panda.JOINT_SPRING_DAMPING = tuple(
            2 * change["spring"] * float(np.sqrt(k * b))
            for k, b in zip(panda.JOINT_STIFFNESS, panda.JOINT_ARMATURE, strict=True)
        )
    if "rate" in change:
        simulate.JointImpedanceController = partial(
            JointImpedanceController, max_torque_step=change["rate"]
        )
    try:
        return scenario, run_scenario(scenario)
    finally:
        panda.JOINT_SPRING_DAMPING, simulate.JointImpedanceController = saved
        objects.D_MIN_RATIO.update(saved_start)


def effective_masses(scenario) -> dict:
    """Effective masses at a scenario's planned contact, along the contact normal (kg).

    ``contact_mass``: ``1 / efc_diagA`` of the contact in the simulated (elastic-joint)
    model, which the contact's damping is scaled with: the reduced mass of the object on
    its mount and the arm's link side, about the object's own mass (it is the lighter).
    ``arm_mass``: the arm's links and rotors moving together (the rigid-joint model, rotor
    inertia as armature), what a contact lasting tens of milliseconds stops.
    """
    import mujoco

    import skcontact.simulation.simulate as simulate
    from skcontact.simulation import objects, panda, protocol

    motion = protocol.MOTIONS[scenario.motion]
    placement = protocol.place(motion, scenario.setup, protocol.extent_function(scenario.obj))
    q = motion.path(min(scenario.setup.phase + 0.01, 1.0))
    xml = panda.scene_xml(objects.object_xml(scenario.obj, placement.pos, placement.quat))
    model = mujoco.MjModel.from_xml_string(xml)
    diag_a = simulate._calibrate_contacts(model, mujoco.MjData(model), scenario, q)
    arm, data = protocol._arm_model()
    data.qpos[:7] = q
    mujoco.mj_forward(arm, data)
    jacobian = np.zeros((3, arm.nv))
    body = int(arm.geom(scenario.setup.geom).bodyid[0])
    mujoco.mj_jac(arm, data, jacobian, None, placement.point.reshape(3, 1), body)
    inertia = np.zeros((arm.nv, arm.nv))
    mujoco.mj_fullM(arm, data, inertia)
    normal = placement.normal @ jacobian
    return {"contact_mass_kg": 1 / diag_a,
            "arm_mass_kg": float(1 / (normal @ np.linalg.solve(inertia, normal)))}


def normal_speed(scenario, rec) -> np.ndarray:
    """Speed of the planned contact point along the contact normal at 200 Hz (m/s)."""
    from skcontact.simulation import protocol

    arm, data = protocol._arm_model()
    placement = rec.meta["scenario"]["placement"]
    normal = np.asarray(placement["normal"])
    along = scenario.setup.along
    heights = []
    for q in rec.q:
        center, axis, half, _ = protocol._capsule(arm, data, scenario.setup.geom, q)
        heights.append((center + (2 * along - 1) * half * axis) @ normal)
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
    """:func:`impact` of one pass under a variant, with what was run."""
    scenario, rec = run_variant(variant, motion, setup, seed, label)
    name = variant if isinstance(variant, str) else repr(variant)
    return {"variant": name, "label": label, "motion": motion, "setup": setup, "seed": seed,
            **impact(scenario, rec)}


#: Motions whose contacts bounce as built (the forearm hits the object), and the others.
FOREARM, OTHERS = ("a2", "c3"), ("a4", "b11", "c4")


def simulate(n_seeds: int, n_jobs: int) -> pd.DataFrame:
    """Every variant against the aluminium profile on the forearm motions' training setups;
    as built and :data:`FIX` on the other motions too, and against the other classes
    (``n_seeds`` objects per setup, another on every setup; one for the other classes)."""
    from joblib import Parallel, delayed

    from skcontact.simulation import MOTIONS, catalog

    # another object on every setup: seed = motion, setup and draw
    jobs = [
        (variant, motion, setup, 100 * m + n_seeds * j + k, "aluminium")
        for variant in VARIANTS
        for m, motion in enumerate(MOTIONS)
        if variant in ("as built", FIX) or motion in FOREARM
        for j, setup in enumerate(catalog(motion, "train"))
        for k in range(n_seeds)
    ]
    jobs += [
        (variant, motion, setup, 100 * m + j, label)
        for variant in ("as built", FIX)
        for label in ("human", "pvc")
        for m, motion in enumerate(MOTIONS)
        for j, setup in enumerate(catalog(motion, "train"))
    ]
    rows = Parallel(n_jobs=n_jobs)(delayed(one_pass)(*job) for job in jobs)
    runs = pd.DataFrame(rows)
    runs["motions"] = np.where(runs["motion"].isin(FOREARM), ", ".join(FOREARM),
                               ", ".join(OTHERS))
    return runs


def simulation_table(runs: pd.DataFrame) -> str:
    """Markdown: per variant, how often a pass bounces, and how the impact looks."""
    lines = [
        "| variant | object | motions | passes | > 1 sensor contact | arm leaves > 50 ms "
        "| arm leaves at all | longest flight, ms: median [10 %, 90 %] "
        "| restitution at the contact point | first impact, ms | peak force, N |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    groups = runs.groupby(["variant", "label", "motions"], sort=False)
    for (variant, label, motions), part in groups:
        flights = part["flight_s"]
        lines.append(
            f"| {variant} | {label} | {motions} | {len(part)} "
            f"| {int((part['sensor_contacts'] > 1).sum())} "
            f"| {int((flights > BOUNCE).sum())} | {int((flights > 0).sum())} "
            f"| {_quantiles(flights)} | {_ratio_quantiles(part['restitution'])} "
            f"| {_quantiles(part['first_impact_s'][flights > 0])} "
            f"| {part['peak_force_n'].median():.0f} |"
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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--out", default="benchmarks/results/contact_durations.md")
    parser.add_argument("--simulate", action="store_true",
                        help="run the simulated variants too (needs MuJoCo)")
    parser.add_argument("--n-seeds", type=int, default=3, help="objects per setup and variant")
    parser.add_argument("--n-jobs", type=int, default=-1)
    parser.add_argument("--runs", default=None, help="also write the simulated passes (CSV)")
    args = parser.parse_args(argv)
    table = pd.concat([sensor_contacts(split) for split in SPLITS], ignore_index=True)
    table = table.sort_values(["split", "label", "motion", "recording", "contact"],
                              key=lambda c: c.map(SPLITS.index) if c.name == "split" else c)
    parts = ["## Sensor contacts per split and class", duration_table(table),
             "## Recordings with bounces", bounce_table(table)]
    if args.simulate:
        start = time.perf_counter()
        runs = simulate(args.n_seeds, args.n_jobs)
        if args.runs:
            runs.to_csv(args.runs, index=False)
        parts += [
            f"{SIMULATED} against an object on the training setups "
            f"({args.n_seeds} aluminium objects per setup, 1 of the other classes; "
            f"{time.perf_counter() - start:.0f} s)",
            simulation_table(runs),
            "Masses at the contact (aluminium, as built; median [10 %, 90 %]):",
            mass_table(runs),
        ]
    out = Path(args.out)
    old = out.read_text(encoding="utf-8") if out.exists() else ""
    if not args.simulate and SIMULATED in old:  # keep the simulated tables of a former run
        parts.append(SIMULATED + old.split(SIMULATED, 1)[1].split(FINDINGS, 1)[0].rstrip())
    text = f"{TITLE}\n\n" + "\n\n".join(parts) + "\n"
    # the findings are written by hand below the tables: keep them
    if FINDINGS in old:
        text += "\n" + FINDINGS + old.split(FINDINGS, 1)[1]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
