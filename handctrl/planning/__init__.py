r"""Force planning: the grasp problem, the QP with inner friction pyramids and LMI stability cuts
(one cut loop for every objective, verdicts confirmed in the true cones by outer pyramids), its
solver backends, the self-checking result (also of given forces), the diagnosis of infeasible
grasps, and batches — of Grasp objects, of arrays, and of files, on local cores or a cluster.

May import: ``handctrl.errors``, ``handctrl._validation``, ``handctrl.theory``.
"""

from handctrl.planning.arrays import BatchCheck, BatchPlan
from handctrl.planning.batch import plan_batch, plan_many
from handctrl.planning.engines import shutdown_workers
from handctrl.planning.grasp import DEFAULT_F_MIN, Grasp
from handctrl.planning.options import OBJECTIVES, Objective, PlanOptions
from handctrl.planning.planner import ForcePlanner, plan_forces
from handctrl.planning.result import ForcePlan, PlanCheck, PlanStatus, evaluate_forces
from handctrl.planning.shards import load_results, plan_file

__all__ = [
    "DEFAULT_F_MIN",
    "OBJECTIVES",
    "BatchCheck",
    "BatchPlan",
    "ForcePlan",
    "ForcePlanner",
    "Grasp",
    "Objective",
    "PlanCheck",
    "PlanOptions",
    "PlanStatus",
    "evaluate_forces",
    "load_results",
    "plan_batch",
    "plan_file",
    "plan_forces",
    "plan_many",
    "shutdown_workers",
]
