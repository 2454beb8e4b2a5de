"""Tick runtime: BehaviorTree.CPP v4 node model (behavior trees and FSMs) in pure Python.

See docs/runtime.md for the node model, semantics and the differences found against BT.CPP.
"""

from .blackboard import Blackboard
from .controls import (
    Fallback,
    IfThenElse,
    Parallel,
    ReactiveFallback,
    ReactiveSequence,
    Sequence,
    SequenceWithMemory,
    WhileDoElse,
)
from .decorators import (
    Delay,
    ForceFailure,
    ForceSuccess,
    Inverter,
    KeepRunningUntilFailure,
    Repeat,
    RetryUntilSuccessful,
    RunOnce,
    Timeout,
)
from .factory import BUILTIN_TYPES, NodeFactory, builtin_factory
from .fsm import ALWAYS, ON_DONE, ON_FAILURE, ON_SUCCESS, Fsm
from .leaves import (
    AlwaysFailure,
    AlwaysSuccess,
    SimpleActionNode,
    SimpleConditionNode,
    SimpleStatefulActionNode,
    SubTreeNode,
    subtree_blackboard,
)
from .node import (
    ActionNode,
    ConditionNode,
    ControlNode,
    DecoratorNode,
    LogicError,
    PortError,
    StatefulActionNode,
    SyncActionNode,
    TreeNode,
)
from .ports import (
    NO_DEFAULT,
    NodeKind,
    NodeManifest,
    PortDirection,
    PortSpec,
    inout_port,
    input_port,
    output_port,
    tree_nodes_model_xml,
)
from .status import Status
from .tracing import TraceEvent, Tracer
from .tree import SimClock, Tree

__all__ = [
    "ALWAYS", "BUILTIN_TYPES", "NO_DEFAULT", "ON_DONE", "ON_FAILURE", "ON_SUCCESS",
    "ActionNode", "AlwaysFailure", "AlwaysSuccess", "Blackboard", "ConditionNode", "ControlNode",
    "DecoratorNode", "Delay", "Fallback", "ForceFailure", "ForceSuccess", "Fsm", "IfThenElse",
    "Inverter", "KeepRunningUntilFailure", "LogicError", "NodeFactory", "NodeKind", "NodeManifest",
    "Parallel", "PortDirection", "PortError", "PortSpec", "ReactiveFallback", "ReactiveSequence",
    "Repeat", "RetryUntilSuccessful", "RunOnce", "Sequence", "SequenceWithMemory", "SimClock",
    "SimpleActionNode", "SimpleConditionNode", "SimpleStatefulActionNode", "StatefulActionNode",
    "Status", "SubTreeNode", "SyncActionNode", "Timeout", "TraceEvent", "Tracer", "Tree", "TreeNode",
    "WhileDoElse", "builtin_factory", "inout_port", "input_port", "output_port", "subtree_blackboard",
    "tree_nodes_model_xml",
]
