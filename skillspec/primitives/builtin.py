"""Attach the behaviour of the built-in leaf types to the catalog (idempotent).

A builder is ``builder(args, ctx) -> behaviour``: an object with ``on_start/on_running/on_halted`` for
actions, a ``node -> bool`` callable for conditions.
"""

from __future__ import annotations

from skillspec.primitives import conditions
from skillspec.primitives.catalog import set_builder
from skillspec.primitives.motion import Approach, Contact
from skillspec.primitives.wiggle import Push, Wiggle

BUILDERS = {
    "Approach": Approach,
    "Contact": Contact,
    "Wiggle": Wiggle,
    "Push": Push,
    "ContactEstablished": conditions.contact_established,
    "Aligned": conditions.aligned,
    "Stuck": conditions.stuck,
    "Inserted": conditions.inserted,
}


def install_builtin_behaviours() -> None:
    """Give every built-in leaf type in the catalog its behaviour."""
    for type_id, builder in BUILDERS.items():
        set_builder(type_id, builder)
