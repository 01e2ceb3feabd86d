"""``inspect``'s presentation: the derived equations of motion in the paper's notation, as text or LaTeX, their op
counts, and the legend (generator/codegen/inspection.py computes what they show).

One table (:data:`FAMILIES`) names every symbol family the equations, outputs and kernels use: its text name,
its LaTeX typography and its definition (the integrals of the paper's Eqs. 29-41 and the project's own). The
text printer, the LaTeX printer and the legend (``inspect --legend``, docs/legend.md) all read it, so a symbol
is called the same in all three. Printing only: the derivation and the kernels keep their own names (the
inverse Gram entries are ``GS_k_l``, ``GB_k_l`` there, printed ``KSinv_k_l``, ``KBinv_k_l``).

The LaTeX form is a fragment for a document with ``\\usepackage{amsmath}``: the equations in one ``align*``
environment, one ``&=`` per equation, long sides broken after a term (``\\bigl( ... \\bigr)`` where a
bracket spans lines), page breaks allowed between equations; everything outside it is a ``%`` comment.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

import sympy as sp
from sympy.printing.str import StrPrinter

from ..names import program

if TYPE_CHECKING:
    from ..codegen.inspection import Inspection, SceneTrace
    from ..symbolic.pointwise import PointwiseModel


# ------------------------------------------------------------------------------------------------ the table
@dataclass(frozen=True)
class Family:
    """One family of symbols.

    ``text`` is the printed name with index letters for the indices (``m11_i_j``: ``m11_1_2`` is one member);
    ``latex`` its typography, the indices in square brackets (``m^{11}_{[ij]}``: letters are the indices in
    order, digits stay). ``formula`` / ``formula_latex`` say what it stands for, ``note`` adds words; ``internal``
    is the base name the derivation uses where it differs from the printed one.
    """

    text: str
    latex: str
    formula: str
    formula_latex: str
    note: str
    source: str
    methods: str
    section: str
    internal: str | None = None

    @property
    def pattern(self) -> re.Pattern:
        parts = [r"(\d+)" if _is_slot(p) else re.escape(p) for p in self.text.split("_")]
        return re.compile("^" + "_".join(parts) + "$")


def _is_slot(part: str) -> bool:
    return len(part) == 1 and part in "ijklm"


_V = "coordinates, inputs and auxiliary quantities"
_I = "modal integrals (constants of the scene)"
_D = "derived constants and point values"
_ALL, _MIX, _OTHERS = "all", "mixed", "nnc, hdv, cl"
_DX = r"\,\mathrm{d}x"
F = Family
FAMILIES: tuple[Family, ...] = (
    # ---- coordinates, inputs, auxiliaries
    F("q1_i", r"q_{[1i]}", "u1 = sum_i phi1_i q1_i", r"u_1 = \textstyle\sum_i \phi_{1i}\, q_{1i}",
      "axial modal coordinate; for HDV the coordinate of the stretch s instead of u1", "Eq. 11", _ALL, _V),
    F("q2_i", r"q_{[2i]}", "u2 = sum_i phi2_i q2_i", r"u_2 = \textstyle\sum_i \phi_{2i}\, q_{2i}",
      "transverse modal coordinate", "Eq. 12", _ALL, _V),
    F("qd1_i", r"\dot{q}_{[1i]}", "d q1_i/dt", r"\mathrm{d}q_{1i}/\mathrm{d}t", "", "", _ALL, _V),
    F("qd2_i", r"\dot{q}_{[2i]}", "d q2_i/dt", r"\mathrm{d}q_{2i}/\mathrm{d}t", "", "", _ALL, _V),
    F("qdd1_i", r"\ddot{q}_{[1i]}", "d^2 q1_i/dt^2", r"\mathrm{d}^2q_{1i}/\mathrm{d}t^2", "", "", _ALL, _V),
    F("qdd2_i", r"\ddot{q}_{[2i]}", "d^2 q2_i/dt^2", r"\mathrm{d}^2q_{2i}/\mathrm{d}t^2", "", "", _ALL, _V),
    F("omega3", r"\omega_3", "omega3(t)", r"\omega_3(t)", "spin rate of frame A about a3 (rad/s), prescribed",
      "Eq. 42", _ALL, _V),
    F("omega3_dot", r"\dot{\omega}_3", "d omega3/dt", r"\mathrm{d}\omega_3/\mathrm{d}t", "(rad/s^2)", "", _ALL, _V),
    F("v1", "v_1", "v1(t)", "v_1(t)", "a1 component of the root's velocity (m/s), prescribed", "Eq. 2", _ALL, _V),
    F("v2", "v_2", "v2(t)", "v_2(t)", "a2 component of the root's velocity (m/s), prescribed", "Eq. 2", _ALL, _V),
    F("v1_dot", r"\dot{v}_1", "d v1/dt", r"\mathrm{d}v_1/\mathrm{d}t", "", "", _ALL, _V),
    F("v2_dot", r"\dot{v}_2", "d v2/dt", r"\mathrm{d}v_2/\mathrm{d}t", "", "", _ALL, _V),
    F("e1_k", r"e_{[1k]}", "int EA psi1_k (u1,x + u2,x^2/2) dx = sum_j A11_k_j q1_j + 1/2 sum_jm A122_k_j_m q2_j q2_m",
      r"\int_0^L EA\,\psi_{1k} \bigl(u_{1,x} + \tfrac12 u_{2,x}^2\bigr)" + _DX,
      "strain projection: the right side of the Galerkin row k", "Eqs. 23, 25", _MIX, _V),
    F("e2_k", r"e_{[2k]}", "int EI psi2_k u2,xx dx = sum_j A22_k_j q2_j", r"\int_0^L EI\,\psi_{2k}\, u_{2,xx}" + _DX,
      "curvature projection", "Eqs. 24, 26", _MIX, _V),
    F("p1_k", r"p_{[1k]}", "eps11 = sum_k psi1_k p1_k, p1 = inv(K^S) e1",
      r"\varepsilon_{11} = \textstyle\sum_k \psi_{1k}\, p_{1k},\ p_1 = (K^S)^{-1} e_1",
      "strain coordinate", "Eqs. 13, 23", _MIX, _V),
    F("p2_k", r"p_{[2k]}", "kappa3 = sum_k psi2_k p2_k, p2 = inv(K^B) e2",
      r"\kappa_3 = \textstyle\sum_k \psi_{2k}\, p_{2k},\ p_2 = (K^B)^{-1} e_2",
      "curvature coordinate", "Eqs. 14, 24", _MIX, _V),
    # ---- modal integrals
    F("M0", "M_0", "int rho dx", r"\int_0^L \rho" + _DX, "the beam's mass", "Eq. 15", _ALL, _I),
    F("S0", "S_0", "int rho x dx", r"\int_0^L \rho\, x" + _DX, "", "Eq. 15", _ALL, _I),
    F("J0", "J_0", "int rho x^2 dx", r"\int_0^L \rho\, x^2" + _DX, "", "Eq. 15", _ALL, _I),
    F("R1_i", r"R^{1}_{[i]}", "int rho phi1_i dx", r"\int_0^L \rho\,\phi_{1i}" + _DX, "", "Eq. 29", _ALL, _I),
    F("R2_i", r"R^{2}_{[i]}", "int rho phi2_i dx", r"\int_0^L \rho\,\phi_{2i}" + _DX, "", "Eq. 29", _ALL, _I),
    F("S1_i", r"S^{1}_{[i]}", "int rho x phi1_i dx", r"\int_0^L \rho\, x\,\phi_{1i}" + _DX, "", "Eq. 30", _ALL, _I),
    F("S2_i", r"S^{2}_{[i]}", "int rho x phi2_i dx", r"\int_0^L \rho\, x\,\phi_{2i}" + _DX, "", "Eq. 30", _ALL, _I),
    F("m11_i_j", r"m^{11}_{[ij]}", "int rho phi1_i phi1_j dx", r"\int_0^L \rho\,\phi_{1i}\phi_{1j}" + _DX, "",
      "Eq. 31", _ALL, _I),
    F("m12_i_j", r"m^{12}_{[ij]}", "int rho phi1_i phi2_j dx", r"\int_0^L \rho\,\phi_{1i}\phi_{2j}" + _DX,
      "the paper's m^21_ij is m12_j_i", "Eq. 31", _ALL, _I),
    F("m22_i_j", r"m^{22}_{[ij]}", "int rho phi2_i phi2_j dx", r"\int_0^L \rho\,\phi_{2i}\phi_{2j}" + _DX, "",
      "Eq. 31", _ALL, _I),
    F("A11_k_j", r"A^{11}_{[kj]}", "int EA psi1_k phi1_j,x dx", r"\int_0^L EA\,\psi_{1k}\phi_{1j,x}" + _DX, "",
      "Eq. 32", _MIX, _I),
    F("A22_k_j", r"A^{22}_{[kj]}", "int EI psi2_k phi2_j,xx dx", r"\int_0^L EI\,\psi_{2k}\phi_{2j,xx}" + _DX, "",
      "Eq. 33", _MIX, _I),
    F("A122_k_j_m", r"A^{122}_{[kjm]}", "int EA psi1_k phi2_j,x phi2_m,x dx",
      r"\int_0^L EA\,\psi_{1k}\phi_{2j,x}\phi_{2m,x}" + _DX, "symmetric in j, m (errata.md #11)", "Eq. 34", _MIX, _I),
    F("C_k_i", r"C_{[ki]}", "dp_k/dq_i", r"C^{ab}_{ki} = \partial p_{ak}/\partial q_{bi}",
      "the paper's C^ab_ki (errata.md #12); eliminated by the chain rule, sum_k (K p)_k C_k_i = "
      "sum_j p_j de_j/dq_i, so no printed equation holds it", "Eqs. 35-39", _MIX, _I),
    F("KS_k_l", r"K^S_{[kl]}", "int EA psi1_k psi1_l dx", r"\int_0^L EA\,\psi_{1k}\psi_{1l}" + _DX,
      "Gram matrix of the strain basis", "Eq. 40", _MIX, _I),
    F("KB_k_l", r"K^B_{[kl]}", "int EI psi2_k psi2_l dx", r"\int_0^L EI\,\psi_{2k}\psi_{2l}" + _DX,
      "Gram matrix of the curvature basis", "Eq. 41", _MIX, _I),
    F("K11_i_j", r"K^{11}_{[ij]}", "int EA phi1_i,x phi1_j,x dx", r"\int_0^L EA\,\phi_{1i,x}\phi_{1j,x}" + _DX,
      "axial stiffness (for HDV, of the stretch)", "project", _OTHERS, _I),
    F("K22_i_j", r"K^{22}_{[ij]}", "int EI phi2_i,xx phi2_j,xx dx", r"\int_0^L EI\,\phi_{2i,xx}\phi_{2j,xx}" + _DX,
      "bending stiffness", "project", _OTHERS, _I),
    F("D122_i_j_k", r"D^{122}_{[ijk]}", "int EA phi1_i,x phi2_j,x phi2_k,x dx",
      r"\int_0^L EA\,\phi_{1i,x}\phi_{2j,x}\phi_{2k,x}" + _DX, "NNC's quadratic coupling", "project", "nnc", _I),
    F("D2222_i_j_k_l", r"D^{2222}_{[ijkl]}", "int EA phi2_i,x phi2_j,x phi2_k,x phi2_l,x dx",
      r"\int_0^L EA\,\phi_{2i,x}\phi_{2j,x}\phi_{2k,x}\phi_{2l,x}" + _DX, "NNC's cubic force", "project", "nnc", _I),
    F("KG_j_k", r"K^G_{[jk]}", "int rho x H_j_k dx = int rho (L^2 - x^2)/2 phi2_j,x phi2_k,x dx",
      r"\int_0^L \rho\, x\, H_{jk}" + _DX + r" = \int_0^L \rho\,\tfrac{L^2 - x^2}{2}\,\phi_{2j,x}\phi_{2k,x}" + _DX,
      "HDV's geometric stiffness, with H_j_k(x) = int_0^x phi2_j,xi phi2_k,xi dxi", "project", "hdv", _I),
    F("KH_j_k", r"K^H_{[jk]}", "int rho H_j_k dx", r"\int_0^L \rho\, H_{jk}" + _DX,
      "HDV's coupling with the root velocity v2", "project", "hdv", _I),
    F("Jt2_i", r"J^{t}_{[i]}", "J_t phi2_i,x(x_t)", r"J_t\,\phi_{2i,x}(x_t)",
      "a tip body's rotary inertia J_t at x_t, coupled with the spin (a scene's [tip] inertia)", "project", _ALL, _I),
    F("Jt22_i_j", r"J^{t}_{[ij]}", "J_t phi2_i,x(x_t) phi2_j,x(x_t)", r"J_t\,\phi_{2i,x}(x_t)\phi_{2j,x}(x_t)",
      "the tip body's rotary inertia in the mass matrix (it adds to m22)", "project", _ALL, _I),
    # ---- derived constants, point values
    F("KSinv_k_l", r"(K^S)^{-1}_{[kl]}", "entry k, l of inv(K^S)", r"\bigl[(K^S)^{-1}\bigr]_{kl}",
      "computed numerically (the derivation's GS_k_l)", "Eq. 23", _MIX, _D, internal="GS"),
    F("KBinv_k_l", r"(K^B)^{-1}_{[kl]}", "entry k, l of inv(K^B)", r"\bigl[(K^B)^{-1}\bigr]_{kl}",
      "computed numerically (the derivation's GB_k_l)", "Eq. 24", _MIX, _D, internal="GB"),
    F("Minv_i_j", r"(M^{-1})_{[ij]}", "entry i, j of inv(M)", r"\bigl[M^{-1}\bigr]_{ij}",
      "M is the constant mass matrix, i, j number q = (q1, q2) from 1; kernel parameters (numbers in a "
      "specialised kernel)", "Eqs. 27-28", _ALL, _D),
    F("phi1o_i", r"\phi_{[1i]}(x_o)", "phi1_i(x_o)", r"\phi_{1i}(x_o)", "at the output point x_o (for the output u1)",
      "project", _ALL, _D),
    F("phi2o_i", r"\phi_{[2i]}(x_o)", "phi2_i(x_o)", r"\phi_{2i}(x_o)", "at the output point x_o (for the output u2)",
      "project", _ALL, _D),
    F("H2o_j_k", r"H_{[jk]}(x_o)", "int_0^x_o phi2_j,x phi2_k,x dx",
      r"H_{jk}(x_o) = \int_0^{x_o} \phi_{2j,x}\phi_{2k,x}" + _DX,
      "HDV's output u1 = s - 1/2 sum_jk H_j_k(x_o) q2_j q2_k", "project", "hdv", _D),
)
_GENERIC = F("I<w>x<p><f>_..", r"\mathrm{I}^{w,p,f}_{\dots}", "int w x^p f dx", r"\int_0^L w\, x^p f" + _DX,
             "any other modal integral: w = rho, EA or EI, f a product of shape functions (each x one derivative), "
             "the indices theirs", "project", _ALL, _I)
del F
_GENERIC_PATTERN = re.compile(r"^I(rho|EA|EI)x(\d+)((?:(?:phi1|phi2|psi1|psi2|H2)x*)+)((?:_\d+)*)$")
_INTERNAL = {f.internal: f.text.split("_")[0] for f in FAMILIES if f.internal}


def text_name(name: str) -> str:
    """The printed text name of a derivation symbol (``GS_1_2`` -> ``KSinv_1_2``; most names are unchanged)."""
    head, _, rest = name.partition("_")
    return f"{_INTERNAL[head]}_{rest}" if head in _INTERNAL and rest else name


def _fill(template: str, tokens: list[str] | None) -> str:
    """``template`` with its [..] index group filled: by ``tokens`` (numbers, in order), or by its letters."""
    def group(m: re.Match) -> str:
        inner = m.group(1)
        if tokens is None:
            return inner
        values, it = [], iter(tokens)
        for ch in inner:
            values.append(ch if ch.isdigit() else next(it))
        if any(len(v) > 1 for v in values):
            return ",".join(values)  # q_{1,10}, m^{11}_{2,10}: unambiguous past nine modes
        return "".join(values) if any(ch.isdigit() for ch in inner) else " ".join(values)

    return re.sub(r"\[([0-9a-z]+)\]", group, template)


def latex_name(name: str) -> str | None:
    """The LaTeX of a printed text name (``m11_1_2`` -> ``m^{11}_{1 2}``, ``q1_3`` -> ``q_{13}``), or None."""
    for f in FAMILIES:
        m = f.pattern.match(name)
        if m:
            return _fill(f.latex, list(m.groups()))
    m = _GENERIC_PATTERN.match(name)
    if m:
        weight, xpow, shapes, ids = m.groups()
        w = {"rho": r"\rho", "EA": "EA", "EI": "EI"}[weight]
        sub = ",".join(i for i in ids.split("_") if i)
        return rf"\mathrm{{I}}^{{{w},{xpow},\mathrm{{{shapes}}}}}_{{{sub}}}"
    return None


def _latex_names(symbols) -> dict:
    """{symbol: LaTeX} for every symbol of the table (the rest keep SymPy's default)."""
    names = {}
    for s in symbols:
        tex = latex_name(text_name(s.name))
        if tex is not None:
            names[s] = tex
    return names


# ------------------------------------------------------------------------------------------------ printers
class _TextPrinter(StrPrinter):
    """SymPy's str form with the table's text names (the terms keep their order: it sorts by the real names)."""

    def _print_Symbol(self, expr):
        return text_name(expr.name)

    _print_Dummy = _print_Symbol


def _text(expr) -> str:
    return _TextPrinter().doprint(expr)


_LINE = 44.0
"""Budget of one right-hand-side line of the LaTeX form, in :func:`_width` units (a 345 pt text width holds
_LHS + _LINE with a quad to spare)."""
_LHS = 22.0
_PAGE_ROWS = 16
"""An equation of more rows than this may break across pages (shorter ones only between equations)."""


def _width(tex: str) -> float:
    """A rough printed width of a LaTeX math string: a glyph 1, a script glyph 0.7, a binary operator 2.5."""
    s = re.sub(r"\\(left|right|bigl|bigr)\b", "", tex)
    s = re.sub(r"\\(dot|ddot|mathrm|tfrac)\b", "", s)
    s = re.sub(r"\\frac\{([^{}]*(?:\{[^{}]*\}[^{}]*)*)\}\{2\}", r"\1", s)  # a half: as wide as its numerator
    s = re.sub(r"\\quad\b", "MM", s)
    s = re.sub(r"\\[A-Za-z]+", "x", s)
    total, depth, script = 0.0, 0, []
    i = 0
    while i < len(s):
        ch = s[i]
        if ch in "^_" and i + 1 < len(s):
            if s[i + 1] == "{":
                script.append(depth)
                depth += 1
                i += 2
                continue
            total += 0.7
            i += 2
            continue
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
            if script and script[-1] == depth:
                script.pop()
        elif ch in "+-=" and i > 0:
            total += 2.5
        elif not ch.isspace():
            total += 0.7 if script else 1.0
        i += 1
    return total


class _Pieces:
    """A LaTeX expression cut into pieces with a line break allowed between any two (after a term)."""

    def __init__(self, names: dict):
        from sympy.printing.latex import LatexPrinter

        self.printer = LatexPrinter(dict(symbol_names=names))

    def tex(self, expr) -> str:
        return self.printer.doprint(expr)

    def of(self, expr, budget: float = _LINE) -> list[str]:
        """Pieces of ``expr``: its terms (with their signs), and the terms inside a long bracketed factor."""
        if not isinstance(expr, sp.Add):
            return self._term(expr, budget)
        pieces: list[str] = []
        for k, term in enumerate(self.printer._as_ordered_terms(expr, order=None)):
            sign = ""
            if k and term.could_extract_minus_sign():
                sign, term = "- ", -term
            elif k:
                sign = "+ "
            parts = self._term(term, budget)
            pieces += [sign + parts[0]] + parts[1:]
        return pieces

    def _term(self, term, budget: float) -> list[str]:
        tex = self.tex(term)
        if _width(tex) <= budget or not isinstance(term, sp.Mul):
            return [tex]
        adds = [f for f in term.args if isinstance(f, sp.Add)]
        if len(adds) != 1:
            return [tex]
        inner = self.of(adds[0], budget)
        rest = sp.Mul(*[f for f in term.args if f is not adds[0]])
        head = "" if rest == 1 else ("- " if rest == -1 else self.tex(rest) + " ")
        if len(inner) == 1:
            return [tex]
        return [head + r"\bigl(" + inner[0]] + inner[1:-1] + [inner[-1] + r"\bigr)"]


def _lines(pieces: list[str], budget: float) -> list[str]:
    """Pieces filled greedily into lines of at most ``budget`` (a piece longer than that gets a line of its own)."""
    lines: list[str] = []
    for p in pieces:
        if lines and _width(lines[-1] + " " + p) <= budget:
            lines[-1] += " " + p
        else:
            lines.append(p)
    return lines


def _latex_equation(lhs: list[str], rhs: list[str]) -> list[str]:
    """One equation as align rows: the left side right-aligned over as many rows as it needs, then ``&=``."""
    left = _lines(lhs, _LHS)
    right = _lines(rhs, _LINE)
    rows = left[:-1] + [f"{left[-1]} &= {right[0]}"] + [rf"&\quad {r}" for r in right[1:]]
    return rows


def _ddot(q) -> str:
    return latex_name(q.name.replace("q", "qdd", 1))


def equations_latex(system, header: list[str]) -> str:
    """The LaTeX fragment: ``%`` comments, then one ``align*`` with the auxiliary definitions and M qdd = f."""
    c = system.coords
    syms = set(c.q)
    for e in list(system.f) + [d for _, d in system.aux] + list(system.M):
        syms |= sp.sympify(e).free_symbols
    syms |= {s for s, _ in system.aux}
    pieces = _Pieces(_latex_names(syms))
    equations = []
    for s, d in system.aux:
        equations.append(_latex_equation([pieces.tex(s)], pieces.of(d)))

    def mass(m) -> str:
        return rf"\left({pieces.tex(m)}\right)" if isinstance(m, sp.Add) else pieces.tex(m)

    for i, fi in enumerate(system.f):
        lhs = [f"{'+ ' if k else ''}{mass(system.M[i, j])} {_ddot(c.q[j])}"
               for k, j in enumerate(j for j in range(system.n) if system.M[i, j] != 0)]
        equations.append(_latex_equation(lhs, pieces.of(fi) if fi != 0 else ["0"]))
    rows = []
    for k, eq in enumerate(equations):
        last = k == len(equations) - 1
        for r, row in enumerate(eq):
            end_of_equation = r == len(eq) - 1
            if last and end_of_equation:
                rows.append(row)
            elif end_of_equation or len(eq) > _PAGE_ROWS:
                # a page may break between two equations, and inside one too long for a page
                rows.append(row + r" \displaybreak[0]\\")
            else:
                rows.append(row + r" \\")
    return "\n".join([f"% {h}" for h in header] + [r"\begin{align*}"] + rows + [r"\end{align*}"])


def _mass_text(m) -> str:
    """A mass entry as a factor: a sum (a tip body's rotary inertia adds to m22) in parentheses."""
    return f"({_text(m)})" if isinstance(m, sp.Add) else _text(m)


def equations_text(system, fmt: str = "text") -> str:
    c = system.coords
    header = [f"{system.method} method, counts (mu1, mu2, nu1, nu2) = {system.counts}"]
    if system.aux:
        header.append("M qdd = f with the auxiliary quantities below (e: strain projections Eq. 25-26, "
                      "p: strain coordinates)")
    else:
        header.append("M qdd = f")
    header.append(f"symbols: {program()} inspect --legend (docs/legend.md)")
    if fmt == "latex":
        header.append(r"LaTeX: needs \usepackage{amsmath}")
        return equations_latex(system, header)
    lines = [f"# {h}" for h in header]
    for s, d in system.aux:
        lines.append(f"{_text(s)} = {_text(d)}")
    for i, fi in enumerate(system.f):
        lhs = " + ".join(f"{_mass_text(system.M[i, j])}*{c.q[j].name.replace('q', 'qdd', 1)}"
                         for j in range(system.n) if system.M[i, j] != 0)
        lines.append(f"[{c.q[i]}]  {lhs} = {_text(fi)}")
    return "\n".join(lines)


def render(inspection: Inspection, fmt: str = "text", ops_only: bool = False) -> str:
    """What ``inspect`` prints: the equations in ``fmt`` (text or latex), the quadrature form's strain energy, and
    the operation counts (only those, as ``ops NAME N`` lines, with ``ops_only``)."""
    op_lines = [f"ops {name} {n}" for name, n in sorted(inspection.ops.items())]
    if ops_only:
        return "\n".join(op_lines)
    title = ("operation counts of the emitted code after CSE" if inspection.form == "unrolled"
             else f"floating-point operations per call of the {inspection.form} form")
    comment = "%" if fmt == "latex" else "#"
    block = [f"{comment} {title}"] + ([f"% {line}" for line in op_lines] if fmt == "latex" else op_lines)
    text = equations_text(inspection.system, fmt)
    if inspection.trace is not None:
        text = trace_text(inspection.trace, comment) + "\n\n" + text
    if inspection.pointwise is not None:
        text += "\n\n" + _pointwise_text(inspection.pointwise, comment)
    return text + "\n\n" + "\n".join(block)


def trace_text(trace: SceneTrace, comment: str = "#", width: int = 116) -> str:
    """The scene's trace as comment lines: the features in force and how each enters, the inputs kept, and the
    numbers a specialised kernel folds in (by their printed names, several to a line)."""
    import textwrap

    kernel = "the specialised kernel" if trace.specialised else "the general kernel (--no-specialize)"
    lines = [f"{comment} scene {trace.scene}, as it reaches {kernel}:"]
    for feature, how in trace.features:
        lines += textwrap.wrap(f"{feature}: {how}", width, initial_indent=f"{comment}   ",
                               subsequent_indent=f"{comment}     ", break_on_hyphens=False)
    dropped = f" (dropped with their terms: {', '.join(trace.dropped_inputs)})" if trace.dropped_inputs else ""
    lines.append(f"{comment} inputs kept: {', '.join(trace.inputs)}{dropped}")
    if not trace.specialised:
        lines.append(f"{comment} numbers: none folded in; the kernel binds its {trace.parameters} parameters from the "
                     "scene at run time")
        return "\n".join(lines)
    zeros = f"; {len(trace.zeros)} more are exact zeros, dropped" if trace.zeros else ""
    lines.append(f"{comment} numbers folded in ({len(trace.numbers)}{zeros}):")
    row = ""
    for cell in (f"{text_name(name)} = {value:.6g}" for name, value in trace.numbers):  # a name with its number
        if row and len(row) + 2 + len(cell) > width:
            lines.append(row)
            row = ""
        row = f"{row}  {cell}" if row else f"{comment}   {cell}"
    return "\n".join(lines + [row])


def _pointwise_text(model: PointwiseModel, comment: str) -> str:
    """The strain energy of a quadrature-form kernel: its pointwise functions of a = u1,x, b = u2,x, c = u2,xx,
    integrated at Gauss-Legendre nodes (generator/symbolic/pointwise.py)."""
    lines = [f"{comment} strain energy, pointwise in a = u1,x, b = u2,x, c = u2,xx (quadrature form; the equations "
             f"above are the inertial part, f = f_inertial - dV/dq):"]
    for p in model.projected:
        lines.append(f"{comment}   {p.name}: the strain {sp.sstr(p.strain.expr)} projected on {p.basis} "
                     f"(weight {p.weight}; Eqs. 23-24), V += 1/2 p^T K p")
    for d in model.densities:
        lines.append(f"{comment}   V += int {d.weight} * ({sp.sstr(d.function.expr)}) dx")
    if model.slope_limit:
        lines.append(f"{comment}   a run stops where |b| passes {model.slope_limit:g} (the slope limit)")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------------ legend
LEGEND_TITLE = "Legend: the symbols of the derived equations"
_INTRO = ("The names that `python -m generator inspect` prints, as text and as LaTeX, and what they stand for, "
          "in the notation of Kim, Hyun & Yoo (2002), Eqs. 29-41, and the project's own. Integrals run over the "
          "beam, 0 <= x <= L; phi1_i, phi2_i are the axial and bending modes, psi1_k, psi2_k the strain and "
          "curvature bases, and ,x is d/dx. Indices count from 1. \"Paper\" gives the paper's equation, or "
          "\"project\" for the project's own names; \"methods\" those whose equations use the symbol.")
_SECTIONS = (_V, _I, _D)


def _rows():
    for section in _SECTIONS:
        yield section, [f for f in FAMILIES if f.section == section] + ([_GENERIC] if section == _I else [])


def legend(fmt: str = "text") -> str:
    """The legend of :data:`FAMILIES`: text, a LaTeX fragment (amsmath), or Markdown (docs/legend.md is this)."""
    if fmt == "markdown":
        return _legend_markdown()
    if fmt == "latex":
        return _legend_latex()
    import textwrap

    lines = [f"# {LEGEND_TITLE}", *textwrap.wrap(_INTRO, 110, initial_indent="# ", subsequent_indent="# ")]
    for section, families in _rows():
        lines += ["", f"# {section}"]
        for f in families:
            words = "; ".join(w for w in (f.note, f.source, f"methods: {f.methods}") if w)
            head = f"{f.text:<15} {_fill(f.latex, None):<26} "
            lines += textwrap.wrap(f"{f.formula}  [{words}]", 112, initial_indent=head,
                                   subsequent_indent=" " * len(head), break_on_hyphens=False)
    return "\n".join(lines)


def _legend_markdown() -> str:
    lines = [f"# {LEGEND_TITLE}", "",
             "<!-- Generated: python -m generator inspect --legend --format markdown > docs/legend.md "
             "(tests/cli/test_inspect.py checks that it is up to date). -->", "", _INTRO, ""]
    for section, families in _rows():
        lines += [f"## {section[0].upper()}{section[1:]}", "",
                  "| text | LaTeX | stands for | note | paper | methods |", "|---|---|---|---|---|---|"]
        for f in families:
            lines.append(f"| `{f.text}` | ${_fill(f.latex, None)}$ | ${f.formula_latex}$ | {f.note} | {f.source} | "
                         f"{f.methods} |")
        lines.append("")
    return "\n".join(lines)


def _tex_text(text: str) -> str:
    """Plain words for LaTeX text mode (the notes): _ ^ & # escaped, <x> in italics."""
    out = text.replace("\\", r"\textbackslash{}").replace("&", r"\&").replace("#", r"\#").replace("_", r"\_")
    out = out.replace("^", r"\^{}")
    return re.sub(r"<(\w)>", r"\\textit{\1}", out)


def _legend_latex() -> str:
    """A description list per section: it wraps and breaks across pages (needs amsmath only)."""
    import textwrap

    lines = [f"% {LEGEND_TITLE}", *textwrap.wrap(_INTRO, 110, initial_indent="% ", subsequent_indent="% "),
             r"% LaTeX: needs \usepackage{amsmath}", r"\begingroup\raggedright"]
    for section, families in _rows():
        lines += ["", rf"\paragraph{{{section[0].upper()}{section[1:]}}}", r"\begin{description}"]
        for f in families:
            words = "; ".join(_tex_text(w) for w in (f.note, f.source, f"methods: {f.methods}") if w)
            words = words[0].upper() + words[1:]
            lines.append(rf"\item[${_fill(f.latex, None)}$] (\texttt{{{_tex_text(f.text)}}}) "
                         rf"${f.formula_latex}$. {words}.")
        lines.append(r"\end{description}")
    return "\n".join(lines + [r"\par\endgroup"])
