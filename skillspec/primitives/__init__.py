"""Leaf types (primitives and conditions) and their catalog."""

from skillspec.primitives.catalog import (
    CATALOG,
    LeafArgs,
    LeafCatalog,
    LeafType,
    register_leaf_type,
    set_builder,
)

__all__ = ["CATALOG", "LeafArgs", "LeafCatalog", "LeafType", "register_leaf_type", "set_builder"]
