"""Real-time contact-state estimation (paper Sec. II-C): numpy only, no other skillspec imports.

See docs/estimation.md for the pipeline, equations and the interpretations of Algorithm 1.
"""

from skillspec.estimation.blackman import BlackmanFilter, blackman_window, group_delay
from skillspec.estimation.contact_state import ContactState, ContactStateEstimator, StateEvent
from skillspec.estimation.zscore import MovingZScore

__all__ = [
    "BlackmanFilter",
    "ContactState",
    "ContactStateEstimator",
    "MovingZScore",
    "StateEvent",
    "blackman_window",
    "group_delay",
]
