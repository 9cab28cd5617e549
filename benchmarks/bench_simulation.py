"""Speed of the simulation: simulated seconds per wall second, and the full data set's build.

Measures, on this machine:

1. the 1 kHz Python controller loop of :func:`skcontact.simulation.run_scenario` (what the
   package uses) against the same elastic-joint model with the controller inside MuJoCo
   (position servos on the rotors, MuJoCo gravity compensation on the links, no Coriolis
   term, no rate limit: not the same physics, the same cost of stepping), stepped from Python
   or by ``mujoco.rollout`` — to check whether moving the controller into MuJoCo would pay;
2. simulated seconds per wall second per core over a few whole recordings (n_jobs=1);
3. the wall time of the paper's data set (85 training + 40 test recordings) with n_jobs=2.

Run::

    python benchmarks/bench_simulation.py --out benchmarks/results/simulation.md
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from skcontact.simulation import (
    MOTIONS,
    back_and_forth,
    extent_function,
    make_scenario,
    objects,
    panda,
    place,
    run_scenario,
    simulate_recording,
    simulate_split,
)
from skcontact.simulation.controller import DAMPING, STIFFNESS


def _in_mujoco_model(scenario):
    """The scenario's scene with a PD actuator per rotor instead of the torque motors."""
    placement = place(scenario.motion, scenario.setup, extent_function(scenario.obj))
    xml = panda.scene_xml(objects.object_xml(scenario.obj, placement.pos, placement.quat))
    motors = xml[xml.index("<actuator>") : xml.index("</actuator>")]
    servos = "<actuator>" + "".join(
        f'<general joint="rotor{i + 1}" gainprm="{k}" biastype="affine" '
        f'biasprm="0 {-k} {-d}" forcerange="{-lim} {lim}"/>'
        for i, (k, d, lim) in enumerate(zip(STIFFNESS, DAMPING, panda.TORQUE_LIMITS, strict=True))
    )
    model = mujoco.MjModel.from_xml_string(xml.replace(motors, servos))
    for name in [*(f"link{i + 1}" for i in range(7)), "hand"]:
        model.body_gravcomp[model.body(name).id] = 1.0
    return model


def controller_comparison(repeats: int = 3) -> dict:
    scenario = make_scenario("a2", "s1", "aluminium", random_state=0, n_passes=1)
    motion = MOTIONS[scenario.motion]
    q_d, dq_d, _ = back_and_forth(
        motion, leg_duration=scenario.leg_duration, dwell=scenario.dwell,
        lead=scenario.lead, tail=0.3, n_passes=1, dt=1e-3,
    )  # fmt: skip
    sim_seconds = q_d.shape[0] * 1e-3
    ctrl = q_d + DAMPING / STIFFNESS * dq_d  # K (q_d - q) + D (dq_d - dq) as K ctrl - K q - D dq
    model = _in_mujoco_model(scenario)
    out = {}

    def best(fn):
        return min(fn() for _ in range(repeats))

    def python_loop():
        t0 = time.process_time()
        run_scenario(scenario)
        return time.process_time() - t0

    rotors = [model.joint(f"rotor{i + 1}").qposadr[0] for i in range(7)]

    def stepped():
        data = mujoco.MjData(model)
        data.qpos[:7] = q_d[0]
        data.qpos[rotors] = q_d[0]
        t0 = time.process_time()
        for u in ctrl:
            data.ctrl[:] = u
            mujoco.mj_step(model, data, 5)
        return time.process_time() - t0

    def rolled():
        data = mujoco.MjData(model)
        data.qpos[:7] = q_d[0]
        data.qpos[rotors] = q_d[0]
        mujoco.mj_forward(model, data)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state = np.empty(mujoco.mj_stateSize(model, spec))
        mujoco.mj_getState(model, data, state, spec)
        controls = np.repeat(ctrl, 5, axis=0)[None]
        t0 = time.process_time()
        rollout.rollout(model, data, state[None], controls)
        return time.process_time() - t0

    out["python 1 kHz controller (the package; includes recording, noise, sensor)"] = best(
        python_loop
    )
    out["controller in MuJoCo actuators, ctrl set from Python each ms"] = best(stepped)
    out["controller in MuJoCo actuators, mujoco.rollout (no Python per step)"] = best(rolled)
    return {k: sim_seconds / v for k, v in out.items()}, sim_seconds


def throughput(n: int = 6) -> tuple[float, float, float]:
    """Simulated seconds, wall seconds and CPU seconds of ``n`` whole recordings."""
    sim = 0.0
    t0, cpu0 = time.perf_counter(), time.process_time()
    for i in range(n):
        motion = list(MOTIONS)[i % 5]
        label = objects.LABELS[i % 3]
        rec = simulate_recording(motion, "s1", label, random_state=i)
        sim += rec.time[-1]
    return sim, time.perf_counter() - t0, time.process_time() - cpu0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--skip-full", action="store_true", help="skip the 85 + 40 build")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)

    load = os.getloadavg()[0]
    speeds, sim_seconds = controller_comparison()
    sim, wall, cpu = throughput()
    lines = [
        "# Simulation speed",
        "",
        f"Machine: {os.cpu_count()} CPU cores, load average {load:.2f} at start "
        f"(shared with other work); MuJoCo {mujoco.__version__}, physics step 0.2 ms, "
        "controller 1 kHz, recording 200 Hz.",
        "",
        f"Controller placement, one recording of {sim_seconds:.1f} simulated s (best of 3, "
        "CPU time, which the other work on the machine does not inflate):",
        "",
        "| controller | simulated s per CPU s |",
        "| --- | --- |",
        *[f"| {k} | {v:.1f} |" for k, v in speeds.items()],
        "",
        f"Whole recordings, one core: {sim:.1f} simulated s in {wall:.1f} s wall, {cpu:.1f} s "
        f"CPU = **{sim / cpu:.1f} simulated s per CPU s** ({sim / wall:.1f} per wall s on "
        "the shared machine; including model building, placement checks and the sensor "
        "model).",
    ]
    if not args.skip_full:
        t0 = time.perf_counter()
        load_full = os.getloadavg()[0]
        train = simulate_split("train", random_state=0, n_jobs=args.n_jobs, progress=False)
        test = simulate_split("test", random_state=0, n_jobs=args.n_jobs, progress=False)
        full = time.perf_counter() - t0
        total = sum(r.time[-1] for r in train + test)
        lines += [
            "",
            f"Paper-sized data set (85 + 40 recordings, 4 passes each, {total:.0f} simulated "
            f"s, `simulate_split(split, random_state=0)`): **{full:.1f} s wall with "
            f"n_jobs={args.n_jobs}** (load average {load_full:.2f} when it started; "
            f"{total / (sim / cpu) / 60:.1f} CPU minutes at the per-CPU rate above).",
        ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
