"""A simulated Franka Emika Panda that reproduces the paper's data collection (MuJoCo).

The arm is built from Franka's published kinematics and identified dynamics with elastic
joints (motor-side rotors on joint springs, read by the torque sensors), driven by a 1 kHz
joint impedance controller, and repeatedly hits a human forearm dummy, a PVC tube or
an aluminium profile placed in its way; the robot's 200 Hz state and the object's contact
sensor become :class:`~skcontact.datasets.Recording` objects.

Needs MuJoCo: ``pip install ".[sim]"``.

Examples
--------
>>> from skcontact.simulation import simulate_recording
>>> rec = simulate_recording("a4", "s1", "aluminium", random_state=0, n_passes=1)
>>> rec.source, rec.label, rec.motion, rec.setup
('simulation', 'aluminium', 'a4', 's1')
"""

try:
    import mujoco  # noqa: F401
except ImportError as exc:  # pragma: no cover - exercised with a monkeypatched import
    raise ImportError(
        "skcontact.simulation needs MuJoCo, which is not installed; install it with "
        'pip install ".[sim]"'
    ) from exc

from .controller import JointImpedanceController, RobotModel
from .objects import PARAMETER_RANGES, ObjectParams, sample_object
from .protocol import (
    CATALOG,
    MOTIONS,
    Motion,
    Setup,
    catalog,
    catalogued_setups,
    disjoint_setups,
    draw_setups,
    path_clearance,
    random_motions,
)
from .robot import ROBOT_B, RobotParams
from .simulate import (
    Scenario,
    SensorModel,
    SimulationDiverged,
    make_scenario,
    plan_generated,
    plan_split,
    run_scenario,
    screen_setup,
    simulate_plan,
    simulate_recording,
    simulate_recordings,
    simulate_split,
)

__all__ = [
    "CATALOG",
    "MOTIONS",
    "PARAMETER_RANGES",
    "ROBOT_B",
    "JointImpedanceController",
    "Motion",
    "ObjectParams",
    "RobotModel",
    "RobotParams",
    "Scenario",
    "SensorModel",
    "Setup",
    "SimulationDiverged",
    "catalog",
    "catalogued_setups",
    "disjoint_setups",
    "draw_setups",
    "make_scenario",
    "path_clearance",
    "plan_generated",
    "plan_split",
    "random_motions",
    "run_scenario",
    "sample_object",
    "screen_setup",
    "simulate_plan",
    "simulate_recording",
    "simulate_recordings",
    "simulate_split",
]
