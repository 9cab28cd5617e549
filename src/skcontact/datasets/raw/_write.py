"""Writing a recording in the published raw layout, so that the reader reads it back."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path, PurePath
from typing import Any

import numpy as np

from ..recording import Recording
from ._layout import (
    ALL_DATA,
    CLOSING_LINE,
    CONTACT_TYPES,
    CSV_HEADER,
    FLOAT_LINES,
    LABELS,
    META,
    TRUE_LABEL,
)


def write_recording(recording: Recording, folder, precision: int | None = None) -> Path:
    """Write a recording in the published raw layout, so that :func:`read_recording` reads it.

    Parameters
    ----------
    recording : Recording
        What to write. Times must be >= 0; they are written as whole seconds plus
        nanoseconds (``secs = floor(t)``, ``nsecs = round(frac * 1e9)``), so they come back
        to the nearest nanosecond (modulo 1e6 s). Sensor rows are written exactly.
    folder : str or path-like
        Recording folder to create (with its parents); existing files are replaced.
    precision : int or None, default=None
        Significant digits of the joint signals; None writes ``repr`` (exact round trip).
    Returns
    -------
    Path
        ``folder``.

    Raises
    ------
    ValueError
        If ``precision`` is not a positive integer, a time is negative or two times round
        to the same nanosecond, the label has no ``contact_type`` (see
        :data:`CONTACT_TYPES`) and ``recording.meta`` gives none, or ``recording.meta``
        contradicts the label or motion.

    Notes
    -----
    ``meta.json`` is ``recording.meta`` with ``contact_type``, ``motion_filename``
    (``<motion>.csv`` unless the meta already names a file of that motion) and ``setup``
    set from the recording, and the published keys it lacks added with their "none" values
    (``date``, ``dynamic`` and the multipliers null, ``start_from_time`` -1). The message
    fields that are not read are written with constant plausible values (``theta`` and
    ``dtheta`` copy ``q`` and ``dq``).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> t = np.arange(3) * 0.005
    >>> z = np.full((3, 7), 0.1)
    >>> rec = Recording(time=t, tau_J=z, tau_J_d=z, q=z, q_d=z, dq=z, dq_d=z, tau_ext=z,
    ...                 sensor_time=np.array([0.004]), label="aluminium")
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     folder = write_recording(rec, f"{tmp}/run")
    ...     lines = (folder / "all_data.txt").read_text().splitlines()
    ...     meta = (folder / "meta.json").read_text()
    >>> len(lines), lines[130], lines[25][:13], lines[-1]
    (391, 'is_fresh: Trueheader: ', 'tau_J: [0.1, ', 'is_fresh: True')
    >>> '"contact_type": "hard"' in meta
    True
    """
    if precision is not None and (
        not isinstance(precision, (int, np.integer)) or isinstance(precision, bool)
        or precision < 1
    ):
        raise ValueError(f"precision must be None or an integer >= 1, got {precision!r}")
    meta = _meta_to_write(recording)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    _write_all_data(recording, folder / ALL_DATA, precision)
    _write_true_label(recording.sensor_time, folder / TRUE_LABEL)
    (folder / META).write_text(json.dumps(meta, indent=4) + "\n", encoding="utf-8")
    return folder


def _meta_to_write(recording: Recording) -> dict[str, Any]:
    meta = dict(recording.meta)
    given = meta.get("contact_type")
    if recording.label in CONTACT_TYPES:
        contact_type = CONTACT_TYPES[recording.label]
        if given is not None and given != contact_type:
            raise ValueError(
                f"label {recording.label!r} is written as contact_type {contact_type!r}, but "
                f"recording.meta gives contact_type {given!r}"
            )
    elif given in LABELS:
        contact_type = given
    else:
        raise ValueError(
            f"label {recording.label!r} has no published contact_type (known labels: "
            f"{sorted(CONTACT_TYPES)}) and recording.meta gives no valid 'contact_type' "
            f"(one of {sorted(LABELS)})"
        )
    motion_file = meta.get("motion_filename")
    if recording.motion is None:
        motion_file = None
    elif motion_file is None or PurePath(motion_file).stem != recording.motion:
        if motion_file is not None:
            raise ValueError(
                f"recording.meta's motion_filename {motion_file!r} is not of motion "
                f"{recording.motion!r}"
            )
        motion_file = f"{recording.motion}.csv"
    defaults = {
        "date": None,
        "dynamic": None,
        "start_from_time": -1,
        "reference_duration_multiplier_lower": None,
        "reference_duration_multiplier_upper": None,
    }
    meta = {**defaults, **meta}
    meta.update(contact_type=contact_type, motion_filename=motion_file, setup=recording.setup)
    return meta


def _vector(values) -> str:
    return ", ".join(map(repr, values))


_ERROR_FLAGS = (
    "joint_position_limits_violation", "cartesian_position_limits_violation",
    "self_collision_avoidance_violation", "joint_velocity_violation",
    "cartesian_velocity_violation", "force_control_safety_violation", "joint_reflex",
    "cartesian_reflex", "max_goal_pose_deviation_violation", "max_path_pose_deviation_violation",
    "cartesian_velocity_profile_safety_violation",
    "joint_position_motion_generator_start_pose_invalid",
    "joint_motion_generator_position_limits_violation",
    "joint_motion_generator_velocity_limits_violation",
    "joint_motion_generator_velocity_discontinuity",
    "joint_motion_generator_acceleration_discontinuity",
    "cartesian_position_motion_generator_start_pose_invalid",
    "cartesian_motion_generator_elbow_limit_violation",
    "cartesian_motion_generator_velocity_limits_violation",
    "cartesian_motion_generator_velocity_discontinuity",
    "cartesian_motion_generator_acceleration_discontinuity",
    "cartesian_motion_generator_elbow_sign_inconsistent",
    "cartesian_motion_generator_start_elbow_invalid",
    "cartesian_motion_generator_joint_position_limits_violation",
    "cartesian_motion_generator_joint_velocity_limits_violation",
    "cartesian_motion_generator_joint_velocity_discontinuity",
    "cartesian_motion_generator_joint_acceleration_discontinuity",
    "cartesian_position_motion_generator_invalid_frame",
    "force_controller_desired_force_tolerance_violation", "controller_torque_discontinuity",
    "start_elbow_sign_inconsistent", "communication_constraints_violation",
    "power_limit_violation", "joint_p2p_insufficient_torque_for_planning",
    "tau_j_range_violation", "instability_detected", "joint_move_in_wrong_direction",
    "cartesian_spline_motion_generator_violation",
    "joint_via_motion_generator_planning_joint_limit_violation",
    "base_acceleration_initialization_timeout",
)


def _message_template() -> str:
    """``%``-template of one 131-line message, without a newline after its last line.

    Its placeholders are seq, secs, nsecs, then tau_J, tau_J_d, q, q_d, dq, dq_d,
    tau_ext_hat_filtered, theta and dtheta; the other fields hold constant plausible values.
    """
    c, s = math.cos(0.3), math.sin(0.3)
    pose = [1.0, 0.0, 0.0, 0.0, 0.0, -c, -s, 0.0, 0.0, s, -c, 0.0, 0.30689, -0.0015, 0.48647, 1.0]
    r = math.sqrt(0.5)
    flange = [r, -r, 0.0, 0.0, r, r, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.1034, 1.0]
    identity = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    inertia = [0.001, 0.0, 0.0, 0.0, 0.0025, 0.0, 0.0, 0.0, 0.0017]
    elbow = [-0.0017453292519943296, -1.0]
    read = None  # a field filled per message
    fields = [
        ("O_T_EE", pose), ("O_T_EE_d", pose), ("F_T_EE", flange), ("F_T_NE", flange),
        ("NE_T_EE", identity), ("EE_T_K", identity), ("m_ee", 0.73), ("I_ee", inertia),
        ("F_x_Cee", [-0.01, 0.0, 0.03]), ("m_load", 0.0), ("I_load", [0.0] * 9),
        ("F_x_Cload", [0.0] * 3), ("m_total", 0.73), ("I_total", inertia),
        ("F_x_Ctotal", [-0.01, 0.0, 0.03]), ("elbow", elbow), ("elbow_d", elbow),
        ("elbow_c", [0.0, 0.0]), ("delbow_c", [0.0, 0.0]),
        ("tau_J", read), ("tau_J_d", read), ("dtau_J", [0.0] * 7), ("q", read), ("q_d", read),
        ("dq", read), ("dq_d", read), ("ddq_d", [0.0] * 7), ("joint_contact", [0.0] * 7),
        ("cartesian_contact", [0.0] * 6), ("joint_collision", [0.0] * 7),
        ("cartesian_collision", [0.0] * 6), ("tau_ext_hat_filtered", read),
        ("O_F_ext_hat_K", [0.5126, -0.3157, 1.2083, -0.0412, 0.0934, 0.0071]),
        ("K_F_ext_hat_K", [0.4813, 0.2975, -1.2211, 0.0388, -0.0915, 0.0069]),
        ("O_dP_EE_d", [0.0] * 6), ("O_T_EE_c", pose), ("O_dP_EE_c", [0.0] * 6),
        ("O_ddP_EE_c", [0.0] * 6), ("theta", read), ("dtheta", read),
    ]
    body = "".join(
        f"{key}: [%s]\n" if value is read
        else f"{key}: [{_vector(value)}]\n" if isinstance(value, list)
        else f"{key}: {value!r}\n"
        for key, value in fields
    )
    flags = "".join(f"  {name}: False\n" for name in _ERROR_FLAGS)
    return (
        "header: \n  seq: %d\n  stamp: \n    secs: %d\n    nsecs: %d\n  frame_id: ''\n"
        + body
        + f"current_errors: \n{flags}last_motion_errors: \n{flags}"
        + "control_command_success_rate: 1.0\nrobot_mode: 2\n"
        + CLOSING_LINE.decode()
    )


def _write_all_data(recording: Recording, path: Path, precision: int | None) -> None:
    time = recording.time
    if time.size == 0:
        raise ValueError("cannot write a recording without samples")
    if time[0] < 0:
        raise ValueError(f"times must be >= 0 to be written as ROS time stamps, got {time[0]!r}")
    secs = np.floor(time).astype(np.int64)
    nsecs = np.rint((time - secs) * 1e9).astype(np.int64)
    carry = nsecs >= 1_000_000_000
    secs[carry] += 1
    nsecs[carry] -= 1_000_000_000
    stamps = secs * 1_000_000_000 + nsecs
    if np.any(np.diff(stamps) <= 0):
        i = int(np.flatnonzero(np.diff(stamps) <= 0)[0]) + 1
        raise ValueError(f"samples {i - 1} and {i} round to the same nanosecond")
    if precision is None:
        fmt = _vector
    else:
        number = f"{{:.{int(precision)}g}}".format

        def fmt(values):
            return ", ".join(map(number, values))

    columns = [[fmt(row) for row in getattr(recording, name).tolist()]
               for _, name, _ in FLOAT_LINES]
    columns += [columns[2], columns[4]]  # theta and dtheta repeat q and dq
    rows = zip(range(time.size), secs.tolist(), nsecs.tolist(), *columns, strict=True)
    template = _message_template()
    with open(path, "w", encoding="ascii", newline="\n") as f:
        while batch := list(itertools.islice(rows, 2000)):
            f.write("".join(template % row for row in batch))
        f.write("\n")


def _write_true_label(sensor_time: np.ndarray, path: Path) -> None:
    whole = np.floor(sensor_time)
    with open(path, "w", encoding="ascii", newline="") as f:
        f.write(",".join(CSV_HEADER) + "\n")
        f.writelines(
            f"{int(s)},{frac!r},{t!r},1\n"
            for s, frac, t in zip(
                whole.tolist(), (sensor_time - whole).tolist(), sensor_time.tolist(), strict=True
            )
        )
