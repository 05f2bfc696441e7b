r"""The hand controller holding an object in MuJoCo (optional extra ``sim``): the scene built from
the hand's URDF, the options of a run, the 1 kHz loop with its contact monitor, the measured,
JSON-ready result and the classified response (growth, creep, settling) (``scene`` and
``response`` → ``result`` → ``options`` and ``loop`` → ``run``).

May import: everything ``handctrl.sim`` may; MuJoCo itself is imported lazily. Never ``scenario``.
"""

from handctrl.sim.mujoco.loop import ContactMonitor, ContactRecord, control_loop
from handctrl.sim.mujoco.options import CONTROL_POINTS, MODES, MujocoOptions
from handctrl.sim.mujoco.response import UNSTABLE_VERDICTS, VERDICTS, Response, classify_response
from handctrl.sim.mujoco.result import (
    SLIDE_THRESHOLD,
    SLIP_RATIO,
    STARTUP,
    MujocoResult,
    Push,
    PushOutcome,
    Recording,
    slide,
)
from handctrl.sim.mujoco.run import prepare_grasp, run_mujoco
from handctrl.sim.mujoco.scene import (
    CONTACT_MODELS,
    PALM_ORIENTATIONS,
    MujocoScene,
    build_scene,
    from_mujoco_quaternion,
    palm_gravity,
    require_mujoco,
    to_mujoco_quaternion,
)

__all__ = [
    "CONTACT_MODELS",
    "CONTROL_POINTS",
    "MODES",
    "PALM_ORIENTATIONS",
    "SLIDE_THRESHOLD",
    "SLIP_RATIO",
    "STARTUP",
    "UNSTABLE_VERDICTS",
    "VERDICTS",
    "ContactMonitor",
    "ContactRecord",
    "MujocoOptions",
    "MujocoResult",
    "MujocoScene",
    "Push",
    "PushOutcome",
    "Recording",
    "Response",
    "build_scene",
    "classify_response",
    "control_loop",
    "from_mujoco_quaternion",
    "palm_gravity",
    "prepare_grasp",
    "require_mujoco",
    "run_mujoco",
    "slide",
    "to_mujoco_quaternion",
]
