"""The names a user picks from: methods, kernel forms, backends and integrators, and the check of them (by
generator/checks.py's one check of a name); the run options' defaults; and the name the program was invoked by.

No SymPy or numpy here: the command line, the API and the run path all read these lists.
"""
from __future__ import annotations

import os
import sys

from .checks import choice

#: The modelling methods. mixed: the paper's proposed mixed-variable method (Eqs. 11-28); nnc: naive
#: nonlinear Cartesian; hdv: hybrid deformation variables; cl: conventional linear (docs/physics.md §2);
#: exact: the mixed method with the exact geometry of the strains (docs/physics.md §10).
METHODS: tuple[str, ...] = ("mixed", "nnc", "hdv", "cl", "exact")
#: The four methods of the paper (Figs. 3 and 5 compare them)
PAPER_METHODS: tuple[str, ...] = ("mixed", "nnc", "hdv", "cl")

#: Kernel forms (docs/architecture.md): unrolled straight-line code after CSE, coefficient tables walked by
#: loops, pointwise functions at quadrature nodes contracted by loops, or auto (the measured fastest).
FORMS: tuple[str, ...] = ("auto", "unrolled", "tables", "quadrature")

#: Which kernel a run uses (``simulate --kernel``): the one specialised to the scene where it is ready, else the
#: general one where that can run the scene (auto, ``pipeline.choose_specialize``); or either, always.
KERNEL_CHOICES: tuple[str, ...] = ("auto", "general", "specialised")

#: Where a kernel runs: compiled C (loaded with ctypes) or generated numpy.
BACKENDS: tuple[str, ...] = ("c", "numpy")

#: The compiled time loops inside every C kernel (generator/runtime/c), and scipy's solve_ivp methods.
COMPILED_INTEGRATORS: dict[str, str] = {
    "native": "Radau IIA of order 5, compiled into the kernel (the default with the C backend)",
    "rodas": "Rodas5P, a Rosenbrock method of order 5(4), compiled into the kernel",
}
SCIPY_INTEGRATORS: dict[str, str] = {
    "radau": "scipy's Radau (implicit, order 5) with the kernel's analytic Jacobian",
    "bdf": "scipy's BDF with the kernel's analytic Jacobian",
    "lsoda": "scipy's LSODA with the kernel's analytic Jacobian",
    "rk45": "scipy's RK45 (explicit; slow on this stiff system)",
    "dop853": "scipy's DOP853 (explicit; slow on this stiff system)",
}
INTEGRATORS: tuple[str, ...] = tuple(COMPILED_INTEGRATORS) + tuple(SCIPY_INTEGRATORS)

#: What a run uses when the caller gives nothing: the output step (s) and the integrator's tolerances (the API,
#: the command line and ``runtime.simulate`` all read these).
DEFAULT_DT_OUT: float = 0.01
DEFAULT_RTOL: float = 1e-6
DEFAULT_ATOL: float = 1e-9

_CHOICES: dict[str, tuple[str, ...]] = {
    "method": METHODS, "form": FORMS, "backend": BACKENDS, "integrator": INTEGRATORS, "kernel": KERNEL_CHOICES,
}


def choices(kind: str) -> tuple[str, ...]:
    """The known names of ``kind``: method, form, backend, integrator or kernel."""
    return _CHOICES[kind]


def program() -> str:
    """The name the user invoked: ``beamgen`` under the console script, else ``python -m generator`` (usage lines
    and messages that name a command use it)."""
    invoked = os.path.basename(sys.argv[0] if sys.argv and sys.argv[0] else "")
    return "beamgen" if invoked.lower().split(".")[0] in ("beamgen", "beamgen-script") else "python -m generator"


def check_choice(kind: str, value: object, field: str | None = None) -> str:
    """``value`` if it is one of the known names of ``kind`` (method, form, backend, integrator, kernel), else an
    InputError naming ``field`` (default: the kind) and the known names."""
    return choice(field or kind, value, _CHOICES[kind], kind)
