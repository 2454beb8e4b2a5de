"""Every constant the C kernels share with Python, defined once: packed float64 layouts, status and state
codes, and the MuJoCo functions the step kernel calls.

Pure data, no imports: ``setup.py`` executes this file and writes ``ss_layouts.h`` (:func:`c_header`) into
the build's include directory; every kernel includes it instead of restating a number, so the C compiler
checks the kernels against it (a code or field the header lost is an undefined identifier, a MuJoCo
function it names is typed from ``mujoco.h``). Each kernel also exports what it was compiled with (built by
the header's X-macros, never by hand), and its Python binding compares that with this module at import
(:func:`kernel_mismatches`): a kernel built from an older copy of this file is refused with
:class:`skillspec.errors.KernelMismatch` instead of running with other numbers.

Layouts map field -> (offset, size) in float64 elements; ``ee_rotation`` and ``rotation_d`` are row-major
3x3 matrices. Code tables map NAME -> int.
"""

STATE_LAYOUT: dict[str, tuple[int, int]] = {
    "q": (0, 7), "dq": (7, 7), "tau_J": (14, 7), "tau_cmd": (21, 7), "ee_position": (28, 3),
    "ee_rotation": (31, 9), "ee_twist": (40, 6), "wrench_ext_hat": (46, 6), "contact_wrench_true": (52, 6),
    "tip_position_true": (58, 3),
}
"""RobotState.packed (skillspec/backends/base.py); written by backends/_franka_step.c."""
STATE_SIZE = 61

COMMAND_LAYOUT: dict[str, tuple[int, int]] = {
    "position_d": (0, 3), "rotation_d": (3, 9), "velocity_d": (12, 6), "stiffness": (18, 6),
    "damping": (24, 6), "wrench_ff": (30, 6), "accel_d": (36, 6), "q_nullspace": (42, 7),
    "nullspace_stiffness": (49, 1), "has_damping": (50, 1), "has_accel_d": (51, 1), "has_q_nullspace": (52, 1),
}
"""ImpedanceCommand.packed (skillspec/control/command.py); read by control/_impedance_kernel.c."""
COMMAND_SIZE = 53

CONTACT_OUTPUT_LAYOUT: dict[str, tuple[int, int]] = {
    "state": (0, 1), "z": (1, 1), "tick": (2, 1), "time": (3, 1), "x_f": (4, 1), "v_f": (5, 1), "f_f": (6, 1),
    "v_ref": (7, 1), "armed": (8, 1), "peak_tick": (9, 1), "x_z0": (10, 1),
}
"""ContactStateEstimator.outputs (skillspec/estimation/contact_state.py); written by _contact_state.c."""
CONTACT_OUTPUT_SIZE = 11

SCALARS_LAYOUT: dict[str, tuple[int, int]] = {
    "depth": (0, 1), "v_z": (1, 1), "residual_force_z": (2, 1), "axial_contact_force": (3, 1),
    "contact_force_norm": (4, 1),
}
"""SkillContext.scalars (skillspec/primitives/context.py); written by primitives/_context_kernel.c, read by the
episode loop (m, m/s, N, N, N)."""
SCALARS_SIZE = 5

CONTACT_STATES: dict[str, int] = {"SEARCHING": 0, "STUCK": 1, "UNSTUCK": 2, "ALIGNED": 3}
"""ContactState codes (skillspec/estimation/contact_state.py; 0..n-1, written to traces)."""
CONTACT_NO_TRANSITION = -1
"""What ContactStateKernel.update returns on a tick without a transition (else the new state's code)."""

STEP_STATUS: dict[str, int] = {"OK": 0, "NONFINITE_TORQUE": 1, "DIVERGED": 2, "REFLEX": 3}
"""What StepKernel.step returns (backends/_franka_step.c; read by backends/mujoco_franka.py)."""
REFLEX_SOURCES: dict[str, int] = {"NONE": 0, "JOINT": 1, "CARTESIAN": 2}
"""StepKernel.reflex[0]: which collision reflex stopped the robot (joint torque, Cartesian wrench)."""
CONTROL_DELAY_MAX = 8
"""Largest control delay the step kernel holds, ticks (``realism.control_delay``'s bound)."""

MUJOCO_FUNCTIONS: tuple[str, ...] = (
    "mj_step1", "mj_step2", "mj_rnePostConstraint", "mj_mulM", "mj_jacSite", "mju_mulMatMatT", "mju_cholFactor",
    "mju_mulMatVec", "mju_cholSolve", "mju_transformSpatial", "mj_objectVelocity", "mj_kinematics", "mj_comPos",
    "mj_comVel", "mj_rne", "mj_version",
)
"""The libmujoco functions the step kernel calls, by their C names: Python looks their addresses up in the
library the bindings loaded (backends/step_kernel.py), the kernel declares one pointer per name typed from
``mujoco.h`` (``SS_MUJOCO_FUNCTIONS``)."""

STEP_VIEWS: tuple[str, ...] = ("qpos", "qvel", "qfrc_applied", "qfrc_passive", "qfrc_bias", "tcp_pos", "tcp_mat",
                               "peg_cfrc", "root_com", "state")
"""The arrays StepKernel binds, in the order of its ``views`` argument: MjData rows of the arm's dofs and
of the TCP site, the peg's cfrc_ext, the subtree com it refers to, RobotState.packed (backends/step_kernel.py)."""
CONTEXT_VIEWS: tuple[str, ...] = ("x_task", "v_task", "wrench_ext_task", "wrench_ext_task_filtered",
                                  "wrench_robot_task", "wrench_ff_task", "scalars", "command", "tool_rotation_d",
                                  "wrench_offset_task", "position_d_task")
"""The arrays ContextKernel binds, in the order of its ``views`` argument: SkillContext's attributes of these
names, ``command`` being ImpedanceCommand.packed (primitives/context.py)."""

#: layout name -> (layout, total size, C macro prefix); the header has PREFIX + FIELD.upper() per field,
#: PREFIX + "SIZE" and the X-macro SS_<NAME>_LAYOUT(X) calling X(field, offset, size) per field
C_LAYOUTS: dict[str, tuple[dict[str, tuple[int, int]], int, str]] = {
    "state": (STATE_LAYOUT, STATE_SIZE, "ST_"),
    "command": (COMMAND_LAYOUT, COMMAND_SIZE, "CMD_"),
    "contact_output": (CONTACT_OUTPUT_LAYOUT, CONTACT_OUTPUT_SIZE, "OUT_"),
    "scalars": (SCALARS_LAYOUT, SCALARS_SIZE, "SC_"),
}

#: code table name -> (codes, C macro prefix); the header has PREFIX + NAME per code and the X-macro
#: SS_<TABLE>(X) calling X(NAME, value) per code
C_CODES: dict[str, tuple[dict[str, int], str]] = {
    "contact_states": (CONTACT_STATES, "CS_"),
    "step_status": (STEP_STATUS, "STEP_"),
    "reflex_sources": (REFLEX_SOURCES, "REFLEX_"),
}

#: view list name -> names; the header has the X-macro SS_<NAME>(X) calling X(V_<NAME>, name) per array, in
#: order (the kernel's enum of view indices and its names for error messages)
C_VIEWS: dict[str, tuple[str, ...]] = {"step_views": STEP_VIEWS, "context_views": CONTEXT_VIEWS}

#: single integer constants: C macro name -> value
C_CONSTANTS: dict[str, int] = {"CS_NO_TRANSITION": CONTACT_NO_TRANSITION, "DELAY_MAX": CONTROL_DELAY_MAX}


def c_header(layouts: dict[str, tuple[dict[str, tuple[int, int]], int, str]] | None = None,
             codes: dict[str, tuple[dict[str, int], str]] | None = None,
             constants: dict[str, int] | None = None, functions: tuple[str, ...] | None = None,
             views: dict[str, tuple[str, ...]] | None = None) -> str:
    """Text of ``ss_layouts.h``: this module's tables (or the ones given, for tests) as C macros."""
    layouts = C_LAYOUTS if layouts is None else layouts
    codes = C_CODES if codes is None else codes
    constants = C_CONSTANTS if constants is None else constants
    functions = MUJOCO_FUNCTIONS if functions is None else functions
    views = C_VIEWS if views is None else views
    lines = ["/* Generated by setup.py from skillspec/layouts.py: do not edit. */",
             "#ifndef SS_LAYOUTS_H", "#define SS_LAYOUTS_H"]
    for name, (layout, size, prefix) in layouts.items():
        for field, (offset, _n) in layout.items():
            lines.append(f"#define {prefix}{field.upper()} {offset}")
        lines.append(f"#define {prefix}SIZE {size}")
        lines.append(f"#define SS_{name.upper()}_LAYOUT(X) " + " ".join(f"X({f}, {o}, {n})" for f, (o, n) in layout.items()))
    for name, (table, prefix) in codes.items():
        for code, value in table.items():
            lines.append(f"#define {prefix}{code} {value}")
        lines.append(f"#define SS_{name.upper()}(X) " + " ".join(f"X({code}, {value})" for code, value in table.items()))
    for name, value in constants.items():
        lines.append(f"#define {name} ({value})")
    for name, arrays in views.items():
        lines.append(f"#define SS_{name.upper()}(X) " + " ".join(f"X(V_{a.upper()}, {a})" for a in arrays))
    lines.append("#define SS_MUJOCO_FUNCTIONS(X) " + " ".join(f"X({f})" for f in functions))
    lines.append("#endif")
    return "\n".join(lines) + "\n"


def kernel_mismatches(kernel: object, expected: dict[str, object]) -> list[str]:
    """Each export of the compiled ``kernel`` module that differs from ``expected`` (name -> what this module
    says now), as ``"NAME: built X, expected Y"``; empty when the kernel was built from this file.

    Dicts are compared with tuple values (the kernels export (offset, size) pairs as tuples or lists)."""
    def plain(v: object) -> object:
        if isinstance(v, dict):
            return {k: tuple(x) if isinstance(x, list | tuple) else x for k, x in v.items()}
        return tuple(v) if isinstance(v, list) else v

    out = []
    for name, want in expected.items():
        if not hasattr(kernel, name):
            out.append(f"{name}: not exported, expected {want!r}")
        elif plain(have := getattr(kernel, name)) != plain(want):
            out.append(f"{name}: built {have!r}, expected {want!r}")
    return out


def check_layout(layout: dict[str, tuple[int, int]], size: int) -> None:
    """Raise ValueError unless the fields tile [0, size) without gaps or overlaps, in order."""
    at = 0
    for name, (offset, n) in layout.items():
        if offset != at or n < 1:
            raise ValueError(f"layout field {name!r} at {offset} (size {n}), expected offset {at}")
        at += n
    if at != size:
        raise ValueError(f"layout fields end at {at}, size is {size}")
