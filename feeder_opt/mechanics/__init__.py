"""Mechanics: push functions per fence side with fence friction, exit models, fence length."""

from .exits import EXIT_MODELS, clean_exit, exit_orientations, next_contact_arc
from .push import PushFunction, friction_angle, jams, push_function

__all__ = [
    "EXIT_MODELS",
    "PushFunction",
    "clean_exit",
    "exit_orientations",
    "friction_angle",
    "jams",
    "next_contact_arc",
    "push_function",
]
