r"""Inspect a grasp in the browser: the meshcat scene (hand, object, contacts, friction cones,
force arrows, stiffness axes), its self-contained HTML page, and headless Chromium screenshots.

May import: everything left of it (``theory`` … ``sim``); never ``scenario``, ``cases`` or ``cli``.

``meshes`` (unit geometry) → ``nodes`` (meshcat nodes and their colours) → ``page`` (the recorded
scene and its HTML) → ``scene`` (hand, object, camera, legend, export) → ``animation`` →
``grasp_viewer`` (:class:`GraspViewer`); ``browser`` drives headless Chromium.
"""

import warnings

with warnings.catch_warnings():
    # meshcat imports pyzmq's zmq.eventloop.ioloop, deprecated since pyzmq 17: a warning about
    # meshcat's code, not the caller's (under -W error it broke `handctrl view`); import it once
    # here, quietly, before the modules that use it
    warnings.filterwarnings("ignore", "zmq.eventloop.ioloop is deprecated", DeprecationWarning)
    import meshcat  # noqa: F401

from handctrl.viewer.browser import PageResult, chromium_path, load_page, render_screenshot
from handctrl.viewer.grasp_viewer import ContactsShown, GraspViewer, cone_colors, force_scale
from handctrl.viewer.nodes import BLUE, GREEN, GREY, RED, YELLOW
from handctrl.viewer.scene import (
    CAMERA_VIEWS,
    OBJECT_COLOR,
    STATUS_KINDS,
    length_label,
    nice_scale,
    view_direction,
)

__all__ = [
    "BLUE",
    "CAMERA_VIEWS",
    "GREEN",
    "GREY",
    "OBJECT_COLOR",
    "RED",
    "STATUS_KINDS",
    "YELLOW",
    "ContactsShown",
    "GraspViewer",
    "PageResult",
    "chromium_path",
    "cone_colors",
    "force_scale",
    "length_label",
    "load_page",
    "nice_scale",
    "render_screenshot",
    "view_direction",
]
