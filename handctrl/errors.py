"""The exceptions of handctrl: one root, :class:`HandctrlError`, with subclasses that carry context.

Bad input raises :class:`GraspError` (also a :class:`ValueError`) naming the argument, what was
expected and what was received. An infeasible request raises :class:`InfeasibleGraspError`, which
holds the problem so that the caller can inspect it.
"""

from __future__ import annotations

from typing import Any


class HandctrlError(Exception):
    """Root of every exception raised by handctrl."""


class GraspError(HandctrlError, ValueError):
    r"""Bad input: a shape, a value or a name that handctrl cannot accept.

    Parameters
    ----------
    message
        Human-readable explanation; it names the argument and what was expected.
    argument
        Name of the offending argument (or field), e.g. ``"normals"``.
    expected
        What was expected, e.g. ``"unit vectors (|n| = 1 ± 1e-6)"``.
    received
        What was received (a short description, not the whole array).
    """

    def __init__(
        self,
        message: str,
        *,
        argument: str | None = None,
        expected: str | None = None,
        received: str | None = None,
    ) -> None:
        super().__init__(message)
        self.argument = argument
        self.expected = expected
        self.received = received


class ConfigError(GraspError):
    """A scenario file that does not match the schema: names the file and the field."""

    def __init__(self, message: str, *, file: str | None = None, field: str | None = None) -> None:
        where = f"{file}: " if file else ""
        at = f"{field}: " if field else ""
        super().__init__(f"{where}{at}{message}", argument=field)
        self.file = file
        self.field = field


class InfeasibleGraspError(HandctrlError):
    """No equilibrium exists inside the friction cones and force bounds.

    Attributes
    ----------
    problem
        The :class:`~handctrl.Grasp` that was asked for.
    plan
        The :class:`~handctrl.ForcePlan` with status ``"infeasible"`` and the diagnosis.
    binding
        Which limits bind (e.g. ``("friction",)``, ``("f_max",)``, ``("wrench",)``).
    """

    def __init__(
        self, message: str, *, problem: Any = None, plan: Any = None, binding: tuple[str, ...] = ()
    ) -> None:
        super().__init__(message)
        self.problem = problem
        self.plan = plan
        self.binding = binding


class ReachError(GraspError):
    """A contact the hand cannot reach (inverse kinematics did not converge to it)."""


class SolverError(HandctrlError):
    """A QP solver failed for a reason other than infeasibility (numerical trouble, iteration cap)."""
