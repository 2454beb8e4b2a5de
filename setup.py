"""C kernels of the 1 kHz loop (everything else is configured in pyproject.toml).

Plain CPython extensions: no numpy or MuJoCo headers and no link step against MuJoCo (the step kernel
calls the libmujoco the bindings loaded, through function pointers). ``-ffp-contract=off`` keeps the
floating-point results the same on every x86-64/aarch64 machine (no fused multiply-add).
"""

from setuptools import Extension, setup

FLAGS = ["-O2", "-std=c11", "-ffp-contract=off", "-fno-fast-math", "-Wall", "-Wextra", "-Wno-unused-parameter",
         "-Wno-missing-field-initializers", "-Wno-cast-function-type"]


def kernel(name: str, source: str) -> Extension:
    return Extension(name, [source], include_dirs=["skillspec/_csrc"], extra_compile_args=FLAGS,
                     depends=["skillspec/_csrc/kernel.h"])


setup(
    ext_modules=[
        kernel("skillspec.control._impedance_kernel", "skillspec/control/_impedance_kernel.c"),
        kernel("skillspec.backends._franka_step", "skillspec/backends/_franka_step.c"),
        kernel("skillspec.estimation._contact_state", "skillspec/estimation/_contact_state.c"),
        kernel("skillspec.primitives._context_kernel", "skillspec/primitives/_context_kernel.c"),
        kernel("skillspec.episode._monitor", "skillspec/episode/_monitor.c"),
    ]
)
