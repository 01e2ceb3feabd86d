"""Emit kernels: a derived system -> one CSE program -> numpy and C source from jinja2 templates.

The kernel of a (method, counts) is general: the modal coefficients are run-time parameters, so one kernel
serves any beam data and basis family. Each kernel comes with ``meta``: its parameter specs (bound by
``generator.runtime.params`` at run time without SymPy), the mass-matrix layout, the Jacobian sparsity and the op counts.
"""
from __future__ import annotations

import inspect
import json
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import sympy as sp
from sympy.core.parameters import distribute

from ..version import __version__
from ..contract import (FUNCTIONS, is_spatial, output_names, NO_FEATURES, Features, as_features, check_fits, kernel_name, resolve_form,
                        scene_features, scene_tag)
from ..symbolic import integrals as ig
from ..symbolic.derive import DerivedSystem, derive
from ..symbolic.symbols import INPUTS, PLANAR_INPUTS, omega
from .optimize import Program, first_order_program, needed_assignments as _needed, operation_counts
from .printing import KernelCPrinter, KernelNumpyPrinter, lambdify_cse
from .templating import environment


@dataclass
class Kernel:
    """A kernel before rendering: its name, metadata and program (unrolled or tables)."""

    name: str
    meta: dict
    program: Program


@dataclass
class GeneratedKernel:
    """What code generation hands on: the kernel's files ({file name: text}: .c, .py and .json), its metadata
    (the .json's content) and the program they were rendered from."""

    name: str
    meta: dict
    files: dict[str, str]
    program: object

    @property
    def sources(self) -> dict[str, str]:
        """{"c": C source, "py": numpy source}."""
        return {"c": self.files[f"{self.name}.c"], "py": self.files[f"{self.name}.py"]}


def _spec(sym: sp.Symbol, system: DerivedSystem):
    if isinstance(sym, sp.Add):  # a mass entry with a tip body's rotary inertia: m22 + Jt22
        return ["sum", *(_spec(term, system) for term in sorted(sym.args, key=lambda a: a.sort_key()))]
    if ig.is_coefficient(sym):
        weight, xpow, factors = ig.key_of(sym)
        return ["integral", weight, xpow, [[f, d, list(i) if isinstance(i, tuple) else i] for f, d, i in factors]]
    point = ig.point_spec(sym)
    if point is not None:
        field, deriv, index = point
        return ["point", field, deriv, list(index) if isinstance(index, tuple) else index]
    if sym in system.derived:
        return ["inverse", *system.derived[sym]]
    if sym.name.startswith("Minv_"):
        _, i, j = sym.name.split("_")
        return ["minv", int(i), int(j)]
    raise ValueError(f"no parameter spec for {sym}")


def _used_symbols(program: Program) -> set[sp.Symbol]:
    used: set[sp.Symbol] = set()
    for _, e in program.assignments:
        used |= e.free_symbols
    for exprs in program.blocks.values():
        for e in exprs:
            used |= sp.sympify(e).free_symbols
    return used


@lru_cache(maxsize=16)
def _derived(method: str, counts: tuple, kinetic_only: bool = False, features: Features = NO_FEATURES) -> DerivedSystem:
    """The derivation is shared by the general kernel and each specialisation (never mutated)."""
    return derive(method, counts, kinetic_only=kinetic_only, features=features)


def build_kernel(system: DerivedSystem, scene=None, form: str = "unrolled") -> Kernel:
    """The kernel of a system; with a ``scene``, specialised to it (``specialize``), else general.

    ``form`` is ``unrolled`` (one CSE program, ``optimize``), ``tables`` (coefficient tables, ``tables``) or
    ``quadrature`` (pointwise functions at nodes, ``quadrature``; the system is then kinetic-only).
    """
    dropped: list[str] = []
    if scene is not None:
        from .specialize import specialize

        system, dropped = specialize(system, scene)
    scene_name = None if scene is None else scene_tag(scene)
    blocks, extra = [], {}
    if form == "tables":
        from .tables import build_tables

        program = build_tables(system)
        params = program.parameters
        used = set(params) | {s for s in system.inputs if _table_uses(program, s)}
        structure, ops = program.jac_structure, program.ops
    elif form == "quadrature":
        from .emit_quadrature import layout
        from .quadrature import build_quadrature

        program = build_quadrature(system, scene)
        used = _used_symbols(program.kinetic) | {omega}  # the loops read omega3 through the kinetic part
        params = program.scalars
        structure, ops = program.jac_structure, program.ops
        blocks = [{k: v for k, v in b.items() if k != "literal"} for b in layout(program)] if program.general else []
        extra = {"quadrature": {"nodes": program.nodes, "rule": [program.rule[0], program.rule[1]],
                                "slope_limit": program.model.slope_limit}}
    else:
        program = first_order_program(system)
        used = _used_symbols(program)
        local = {s for s, _ in program.assignments}
        y = set(system.coords.y)
        params = sorted((s for s in used if s not in local and s not in y and s not in INPUTS), key=lambda s: s.name)
        structure, ops = program.jac_structure, None
    # The mass layout binds M^-1 at run time; a specialised kernel has M^-1 folded in and needs none.
    mass = [] if system.minv_values is not None else [
        [_spec(system.M[i, j], system) if system.M[i, j] != 0 else None for j in range(system.n)] for i in range(system.n)
    ]
    meta = {
        "generator": __version__,
        "kernel": kernel_name(system.method, system.counts, scene_name, form, system.features),
        "form": form,
        "method": system.method,
        "counts": list(system.counts),
        "n": system.n,
        "states": 2 * system.n,
        "scene": scene_name,
        "inputs": [s.name for s in system.inputs if s in used],
        "parameters": [[s.name, _spec(s, system)] for s in params],
        **({"blocks": blocks} if blocks else {}),
        **({"features": sorted(system.features)} if system.features else {}),
        "mass": mass,
        "jac_structure": [list(rc) for rc in structure],
        "dropped": dropped,
        **extra,
    }
    meta["ops"] = dict(ops) if ops is not None else operation_counts(program)
    return Kernel(meta["kernel"], meta, program)


def _table_uses(program, sym: sp.Symbol) -> bool:
    """Whether a tables program reads the input ``sym`` (its workspace slot appears in a term)."""
    slot = program.layout.index(sym.name)
    return any(slot in tab.var for tab in (program.dyn, program.out, program.energy))


def _symbol_map(kernel: Kernel, system_y) -> dict[sp.Symbol, str]:
    m: dict[sp.Symbol, str] = {}
    for k, s in enumerate(system_y):
        m[s] = f"y[{k}]"
    for k, s in enumerate(INPUTS):
        m[s] = f"u[{k}]"
    for k, (name, _) in enumerate(kernel.meta["parameters"]):
        m[sp.Symbol(name, real=True)] = f"par[{k}]"
    return m


#: C functions with more straight-line assignments than this are split into parts that share a workspace
#: array. GCC's register allocation and combiner grow faster than linearly with the size of one function:
#: measured, the unsplit n = 10 Jacobian (1672 statements) took 31 s of CPU at -O1, most of it in IRA/LRA.
C_CHUNK = 250

#: The functions the compiled time loops call at every stage or step: built for AVX2 beside the baseline ISA
#: (BEAMGEN_HOT in generator/runtime/c/beamgen_support.h).
HOT_FUNCTIONS = ("rhs", "jac")


def _function(kernel: Kernel, name: str, printer, chunk: int, workspace_printer, literal=None, doc=None) -> dict:
    """One block of the program as C statements; split into parts sharing a workspace above ``chunk``.

    ``literal(text)`` spells a constant where the statement's type needs it (the vector stage function): a number,
    or an expression of the parameters alone (scalars there, where the state, inputs and temporaries are vectors;
    the 3-D kernels have such temporaries)."""
    exprs = kernel.program.blocks[name]
    scalars = {sp.Symbol(p, real=True) for p, _ in kernel.meta["parameters"]}
    assigns = _needed(kernel.program, exprs)
    split = len(assigns) > chunk
    pr = workspace_printer if split else printer

    def rhs(e) -> str:
        text = pr.doprint(e)
        return literal(text) if literal is not None and sp.sympify(e).free_symbols <= scalars else text

    lines = [(pr.doprint(s), rhs(e)) for s, e in assigns]
    position = {s: k for k, (s, _) in enumerate(kernel.program.assignments)}
    return {
        "name": name,
        "doc": doc or FUNCTIONS[name],
        "hot": name in HOT_FUNCTIONS,
        "size": len(exprs),
        "zero_fill": any(e == 0 for e in exprs),
        "assignments": [] if split else lines,
        "parts": [lines[i : i + chunk] for i in range(0, len(lines), chunk)] if split else [],
        "work": max(position[s] for s, _ in assigns) + 1 if split else 0,  # workspace entries the parts use
        "outputs": [(k, rhs(e)) for k, e in enumerate(exprs) if e != 0],
    }


def _vector_literal(text: str) -> str:
    """A constant in the rhs on four-lane vectors (``<prefix>_rhs_stages``, the Radau stages in one call).

    Every other statement is the scalar rhs's. A split rhs splits the same way; the integrator allocates its
    workspace (four times the scalar one would not fit every thread's stack)."""
    return f"(beamgen_v4d){{{text}, {text}, {text}, {text}}}"


def _header(kernel: Kernel) -> dict:
    meta = kernel.meta
    return {
        "title": f"beamgen kernel {meta['kernel']}: rotating-beam equations of motion ({meta['method']} method)",
        "version": __version__,
        "method": meta["method"],
        "counts": ", ".join(map(str, meta["counts"])),
        "scene": meta["scene"] or "any (coefficients are run-time parameters)",
        "states": meta["states"],
        "parameters": len(meta["parameters"]),
        "inputs": ", ".join(meta["inputs"]) or "none",
        "ops": sorted(meta["ops"].items()),
    }


def c_prefix(kernel: Kernel) -> str:
    return "bg_" + kernel.name


def render_c(kernel: Kernel, ysyms) -> str:
    symbols = _symbol_map(kernel, ysyms)
    # In split functions every assigned quantity lives in the workspace w[], indexed by program position.
    workspace = dict(symbols)
    workspace.update({s: f"w[{k}]" for k, (s, _) in enumerate(kernel.program.assignments)})
    printer, workspace_printer = KernelCPrinter(symbols), KernelCPrinter(workspace)
    functions = [_function(kernel, name, printer, C_CHUNK, workspace_printer) for name in kernel.program.blocks]
    return environment().get_template("c/kernel/unrolled.c.j2").render(
        header=_header(kernel), prefix=c_prefix(kernel), functions=functions,
        workspace_size=max(1, len(kernel.program.assignments)),
        stages=_function(kernel, "rhs", printer, C_CHUNK, workspace_printer, _vector_literal),
        fixed_states=kernel.meta["states"], outputs=len(output_names(kernel.meta)),
    )


def _inlined(program: Program, exprs) -> list[sp.Expr]:
    """A block's expressions in y, u and par alone: the program's assignments substituted back (as a DAG)."""
    full: dict[sp.Symbol, sp.Expr] = {}
    for s, e in _needed(program, exprs):
        full[s] = e.xreplace(full)
    return [sp.sympify(e).xreplace(full) for e in exprs]


def _lambdified(name: str, args: list[sp.Symbol], exprs: list[sp.Expr]) -> tuple[str, set[str]]:
    """``sympy.lambdify`` source of one function, renamed ``_<name>``, and the modules it needs.

    The arguments are plain symbols, so lambdify needs no dummies and the source is the same in every session.
    CSE is lambdify's own hook (``lambdify_cse``, ``order='none'``), one pass over this function's outputs.
    """
    printer = KernelNumpyPrinter()
    fn = sp.lambdify(args, exprs, modules="numpy", printer=printer, use_imps=False, docstring_limit=0,
                     cse=lambdify_cse)
    source = inspect.getsource(fn)
    if "Dummy" in source or not source.startswith("def _lambdifygenerated("):
        raise AssertionError(f"lambdify renamed an argument of {name}: the source would not be reproducible")
    imports = {mod for mod, names in printer.module_imports.items() if names}
    if imports - {"numpy"}:
        raise AssertionError(f"{name} needs {sorted(imports)}: a ready kernel may import numpy only")
    return source.replace("def _lambdifygenerated(", f"def _{name}(", 1), imports


def numpy_functions(kernel: Kernel, ysyms, names=None, docs=None) -> tuple[list[dict], set[str]]:
    """Per block of the kernel's program (or of ``names``): the ``sympy.lambdify`` source of its non-zero outputs,
    with what the template's wrapper needs (size, non-zero index, the call)."""
    inputs = INPUTS if is_spatial(kernel.meta["counts"]) else PLANAR_INPUTS
    args = [*ysyms, *inputs, *(sp.Symbol(name, real=True) for name, _ in kernel.meta["parameters"])]
    call = "*y.tolist(), *u.tolist()" + (", *par.tolist()" if kernel.meta["parameters"] else "")
    functions, imports = [], set()
    for name in names or kernel.program.blocks:
        exprs = kernel.program.blocks[name]
        # Rebuilt expressions would distribute numbers over sums (2.0*(a + b) -> 2.0*a + 2.0*b) and lose the
        # factored M^-1 and chain-rule products: measured, 1.8x the operations in a specialised Jacobian.
        with distribute(False):
            inlined = _inlined(kernel.program, exprs)
            nonzero = [k for k, e in enumerate(inlined) if e != 0]
            source, mods = _lambdified(name, args, [inlined[k] for k in nonzero])
        imports |= mods
        functions.append({
            "name": name, "doc": (docs or FUNCTIONS)[name], "size": len(exprs), "source": source, "call": call,
            "index": None if len(nonzero) == len(exprs) else repr(nonzero),
        })
    return functions, imports


def render_numpy(kernel: Kernel, ysyms) -> str:
    """The numpy kernel: per function, ``sympy.lambdify`` of its non-zero outputs, called by a contract wrapper.

    ``_<name>(*y, *u, *par)`` returns the non-zero entries; ``<name>(y, u, par, out=None)`` writes them into the
    flat output array (the rest are structural zeros).
    """
    functions, imports = numpy_functions(kernel, ysyms)
    return environment().get_template("numpy/unrolled.py.j2").render(
        header=_header(kernel),
        import_numpy=bool(imports),
        # a kernel without parameters (specialised) takes par but has nothing to unpack from it
        call=functions[0]["call"],
        meta="json.loads(" + repr(json.dumps(kernel.meta, sort_keys=True)) + ")",
        functions=functions,
    )


def _quadrature_sources(kernel: Kernel, system: DerivedSystem, on_c_source) -> tuple[str, str]:
    """C and numpy source of a quadrature kernel: its kinetic program printed as the unrolled form's, the
    pointwise functions and the loops (emit_quadrature); ``on_c_source(name, c)`` is called between the two."""
    from . import emit_quadrature as eq

    prog = kernel.program
    kin = Kernel(kernel.name, kernel.meta, prog.kinetic)
    symbols = _symbol_map(kernel, system.coords.y)
    c = eq.render_c(prog, kin, c_prefix(kernel), _header(kernel), symbols,
                    lambda k, name, pr: _function(k, name, pr, 10**9, pr, doc=eq.KINETIC[name]), environment())
    on_c_source(kernel.name, c)
    kinetic, _ = numpy_functions(kin, system.coords.y, names=list(eq.KINETIC), docs=eq.KINETIC)
    point = eq.pointwise_numpy_sources(prog, _lambdified)
    py = eq.render_numpy(prog, _header(kernel), kernel.meta, kinetic, point, environment())
    return c, py


def meta_json(kernel: Kernel) -> str:
    return json.dumps(kernel.meta, sort_keys=True, indent=1) + "\n"


def generate(method: str, counts, scene=None, form: str = "auto",
             on_c_source: Callable[[str, str], None] | None = None,
             features: Features | None = None) -> GeneratedKernel:
    """Derive and emit one kernel. With a ``scene`` the kernel is specialised to it (see ``specialize``);
    without, it is general. ``form`` is ``unrolled``, ``tables``, ``quadrature`` or ``auto``
    (``contract.resolve_form``); ``on_c_source`` as in :func:`generate_system`. ``features`` are the derivation
    features (contract.FEATURES; default: those the scene needs, ``contract.scene_features``)."""
    counts = tuple(int(c) for c in counts)
    form = resolve_form(method, counts, form)
    if features is None:
        features = NO_FEATURES if scene is None else scene_features(scene)
    system = _derived(method, counts, kinetic_only=form == "quadrature", features=as_features(features))
    return generate_system(system, scene, form, on_c_source)


def generate_system(system: DerivedSystem, scene=None, form: str = "auto",
                    on_c_source: Callable[[str, str], None] | None = None) -> GeneratedKernel:
    """Emit the kernel of a derived system (specialised to ``scene`` if given). The quadrature form takes a
    kinetic-only system (derive(..., kinetic_only=True)); the others take a whole one.

    ``on_c_source(name, c_text)`` is called as soon as the C source exists, before the numpy source is printed:
    the pipeline starts the C compiler there, so the two run at once (at n = 20 printing the numpy source takes
    a third of the generation time)."""
    on_c_source = on_c_source or (lambda name, c: None)
    form = resolve_form(system.method, system.counts, form)
    if (form == "quadrature") != system.kinetic_only:  # the same derivation, features and all, in the other part
        system = _derived(system.method, tuple(system.counts), kinetic_only=form == "quadrature",
                          features=system.features)
    if scene is not None:  # refused before the work: specialised to a scene whose terms the system lacks
        check_fits({"kernel": kernel_name(system.method, system.counts, None, form, system.features),
                    "features": sorted(system.features), "counts": list(system.counts)}, scene)
    kernel = build_kernel(system, scene, form)
    if form == "tables":
        from . import emit_tables

        templates = environment()
        c = emit_tables.render_c(kernel.program, c_prefix(kernel), _header(kernel), FUNCTIONS, templates)
        on_c_source(kernel.name, c)
        py = emit_tables.render_numpy(kernel.program, _header(kernel), kernel.meta, FUNCTIONS, templates)
    elif form == "quadrature":
        c, py = _quadrature_sources(kernel, system, on_c_source)
    else:
        ysyms = system.coords.y
        c = render_c(kernel, ysyms)
        on_c_source(kernel.name, c)
        py = render_numpy(kernel, ysyms)
    files = {f"{kernel.name}.c": c, f"{kernel.name}.py": py, f"{kernel.name}.json": meta_json(kernel)}
    return GeneratedKernel(kernel.name, kernel.meta, files, kernel.program)
