"""Reach: set-based propagation of whole boxes of starts through the switched affine loop.

Every mode of the closed loop is affine (Eq. 16-18), so at a fixed switching sequence the
states reached from a box of starts are an affine image of it; all the nonlinearity is in
the switch times (zone guards of Eq. 10: circles and lines; dwell expiries of Eq. 11).
This engine encloses every start's state as an affine form in the start offset plus a
certified remainder, carried event by event (each start at its own switch time,
:mod:`~mapof_hybrid.reach.events`), and bounds the clearance of the whole box
(:func:`box_bound` -> :class:`BoxBound`). The same linear parts are the exact
sensitivities of one run (:func:`sensitivity`). An engine beside ``sim``: it uses the
model and the simulator's closed-form flows; ``safety`` composes it into region
certificates.
"""

from __future__ import annotations

from .boxbound import box_bound
from .result import BoxBound
from .sensitivity import EventSensitivity, GrazingError, RunSensitivity, sensitivity

__all__ = [
    "BoxBound",
    "EventSensitivity",
    "GrazingError",
    "RunSensitivity",
    "box_bound",
    "sensitivity",
]
