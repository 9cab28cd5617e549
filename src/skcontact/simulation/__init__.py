"""A simulated Franka Emika Panda that reproduces the paper's data collection (MuJoCo).

The arm is built from Franka's published kinematics and identified dynamics with elastic
joints (motor-side rotors on joint springs, read by the torque sensors), driven by a 1 kHz
joint impedance controller, and repeatedly hits a human forearm dummy, a PVC tube or
an aluminium profile placed in its way; the robot's 200 Hz state and the object's contact
sensor become :class:`~skcontact.datasets.Recording` objects.

The modules, from the bottom up: ``panda`` (the arm's MJCF), ``objects`` (the objects and
their contact parameters), ``robot`` (how a robot differs from the nominal one),
``controller``, ``motions`` (the five motions, their trajectories), ``placement`` (setups,
the placement solver, drawing setups and new motions), ``catalogue`` (the frozen named
setups, package data), ``scenario`` (what one recording draws), ``scene`` (its MuJoCo
scene), ``physics`` (the control loop, the sensor, the recording), ``runs`` (one
recording, a plan in parallel), ``plans`` (the splits and the generated sets' plans) and
``generated`` (the shipped generated plans). Import the public names from
``skcontact.simulation`` itself, not from its modules.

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

from .catalogue import CATALOGUE, catalogue, catalogued_setups, disjoint_setups
from .controller import JointImpedanceController, RobotModel
from .motions import MOTIONS, Motion, back_and_forth, path_clearance
from .objects import PARAMETER_RANGES, ObjectParams, sample_object
from .physics import SimulationDiverged, run_scenario
from .placement import (
    GENERATED_GEOMS,
    Placement,
    Setup,
    draw_setups,
    extent_function,
    place,
    random_motions,
)
from .plans import (
    plan_from_setups,
    plan_generated,
    plan_split,
    simulate_recordings,
    simulate_split,
)
from .robot import ROBOT_B, RobotParams
from .runs import screen_setup, simulate_plan, simulate_recording
from .scenario import Scenario, SensorModel, make_scenario
from .scene import arm_effective_mass

__all__ = [
    "CATALOGUE",
    "GENERATED_GEOMS",
    "MOTIONS",
    "PARAMETER_RANGES",
    "ROBOT_B",
    "JointImpedanceController",
    "Motion",
    "ObjectParams",
    "Placement",
    "RobotModel",
    "RobotParams",
    "Scenario",
    "SensorModel",
    "Setup",
    "SimulationDiverged",
    "arm_effective_mass",
    "back_and_forth",
    "catalogue",
    "catalogued_setups",
    "disjoint_setups",
    "draw_setups",
    "extent_function",
    "make_scenario",
    "path_clearance",
    "place",
    "plan_from_setups",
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
