"""Expression printers for the generated kernels, and the one CSE pass (generation path only: imports SymPy).

Both printers share the rules that shape the generated code:

* small integer powers print as products: ``x**2 -> x*x`` up to ``x**4``; ``x**-1 -> 1.0/x``,
  ``x**-2 -> 1.0/(x*x)`` up to ``-4``; ``x**(1/2) -> sqrt(x)``, ``x**(-1/2) -> 1.0/sqrt(x)``; in C also
  ``x**(3/2) -> (x*sqrt(x))``, ``x**(-5/2) -> (1.0/(x*x*sqrt(x)))`` up to ``n + 1/2`` with ``n = 4``
  (parenthesised: a sqrt and products cost less than pow, to an ulp or so); any other power
  is ``pow(x, e)`` in C and ``x**e`` in Python. A power printed as a product or quotient binds like a product,
  so it is parenthesised wherever a product would be (``y/(x*x)``, ``2.0*(x*x)``, ``-(x*x)``);
* numbers print as double literals that round-trip exactly: Floats as ``repr(float(value))`` (the shortest
  string that reads back as the same double; deterministic), integers as ``2.0``, rationals as the correctly
  rounded double of p/q (``0.5``, ``0.3333333333333333``), pi and friends as their double value;
* symbols print through ``symbol_map`` (e.g. ``{q1_1: "y[0]", m11_1_1: "par[3]"}``); symbols not in the map,
  such as CSE temporaries, print by name.
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping, Sequence

import sympy
from sympy.core.mul import _keep_coeff
from sympy.core.numbers import equal_valued
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import PRECEDENCE, precedence

from .templating import double_literal

__all__ = [
    "MAX_PRODUCT_POWER",
    "KernelCPrinter",
    "KernelNumpyPrinter",
    "cse_assignments",
    "lambdify_cse",
    "count_ops",
]

#: Largest |integer exponent| printed as a product instead of a pow() call.
MAX_PRODUCT_POWER = 4
#: A numpy-printed sum of more terms than this is printed in parenthesised groups of ADD_GROUP terms
ADD_GROUP_ABOVE, ADD_GROUP = 1000, 250

_MUL = PRECEDENCE["Mul"]
_ADD = PRECEDENCE["Add"]
_ATOM = PRECEDENCE["Atom"]


class _KernelPrinterRules:
    """The printing rules shared by the C and the numpy printer (a mixin placed before the SymPy printer)."""

    def _init_symbol_map(self, symbol_map: Mapping[sympy.Symbol, str] | None) -> None:
        self.symbol_map = dict(symbol_map or {})

    # -- symbols -------------------------------------------------------------------------------------------
    def _print_Symbol(self, expr):
        mapped = self.symbol_map.get(expr)
        if mapped is not None:
            return mapped
        return super()._print_Symbol(expr)

    # -- numbers -------------------------------------------------------------------------------------------
    def _print_Float(self, expr):
        text = double_literal(float(expr))
        return text if text is not None else self._print_nonfinite(float(expr))

    def _print_Integer(self, expr):
        n = int(expr)
        if abs(n) <= 2**53:
            return f"{n}.0"
        return self._print_Float(sympy.Float(n))

    def _print_Rational(self, expr):
        value = int(expr.p) / int(expr.q)  # int / int is correctly rounded in Python
        text = double_literal(value)
        return text if text is not None else self._print_nonfinite(value)

    _print_Half = _print_Rational

    def _print_NumberSymbol(self, expr):
        return self._print_Float(sympy.Float(expr.evalf(30)))

    _print_Pi = _print_Exp1 = _print_EulerGamma = _print_GoldenRatio = _print_Catalan = _print_NumberSymbol
    _print_TribonacciConstant = _print_NumberSymbol

    # -- powers --------------------------------------------------------------------------------------------
    @staticmethod
    def _product_exponent(exp) -> int | None:
        """n if a power with exponent ``exp`` prints as a product (n > 0) or a reciprocal product (n < 0)."""
        if exp.is_Integer and 1 <= abs(int(exp)) <= MAX_PRODUCT_POWER:
            return int(exp)
        return None

    def _prints_as_product(self, expr) -> bool:
        if not (expr.is_Pow and expr.exp.is_Number):
            return False
        return self._product_exponent(expr.exp) not in (None, 1) or equal_valued(expr.exp, -0.5)

    def _effective_precedence(self, item) -> int:
        """Precedence of ``item`` as these printers print it (a power printed as x*x binds like a product)."""
        if getattr(item, "is_Pow", False) and self._prints_as_product(item):
            return _MUL
        if getattr(item, "is_Rational", False) and not item.is_Integer:
            return _ADD if item.p < 0 else _ATOM  # printed as a decimal literal
        return precedence(item)

    def parenthesize(self, item, level, strict=False):
        prec = self._effective_precedence(item)
        if prec < level or (not strict and prec <= level):
            return "(%s)" % self._print(item)
        return self._print(item)

    def _product(self, base, n: int) -> str:
        factor = self.parenthesize(base, _MUL)
        return "*".join([factor] * n)

    def _print_Mul(self, expr):
        """CodePrinter._print_Mul with one change: factors, numerator and denominator alike, are parenthesised
        at the precedence of a product, also when the whole product carries a minus sign (SymPy then uses the
        precedence of a sum, which would print -2*x/y**3 as -2.0*x/y*y*y)."""
        coeff, rest = expr.as_coeff_Mul()
        sign = ""
        if coeff < 0:
            expr = _keep_coeff(-coeff, rest)
            sign = "-"
        if self.order in ("old", "none"):
            factors = sympy.Mul.make_args(expr)
        else:
            factors = expr.as_ordered_factors()
        numerator, denominator = [], []
        for item in factors:
            if item.is_commutative and item.is_Pow and item.exp.is_Rational and item.exp.is_negative:
                if equal_valued(item.exp, -1):
                    denominator.append(item.base)
                else:
                    denominator.append(sympy.Pow(item.base, -item.exp, evaluate=False))
            else:
                numerator.append(item)
        numerator = numerator or [sympy.S.One]
        if len(numerator) == 1 and sign:
            # unary minus binds between * and ** in both C and Python
            num_str = [self.parenthesize(numerator[0], 0.5 * (PRECEDENCE["Pow"] + _MUL))]
        else:
            num_str = [self.parenthesize(item, _MUL) for item in numerator]
        den_str = [self.parenthesize(item, _MUL) for item in denominator]
        text = sign + "*".join(num_str)
        if len(den_str) == 1:
            text += "/" + den_str[0]
        elif den_str:
            text += "/(%s)" % "*".join(den_str)
        return text

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.base, expr.exp
        n = self._product_exponent(exp) if exp.is_Number else None
        if n is not None and n > 0:
            return self._product(base, n)
        if n == -1:
            return f"1.0/{self.parenthesize(base, _MUL)}"
        if n is not None:
            return f"1.0/({self._product(base, -n)})"
        if equal_valued(exp, 0.5):
            return f"{self._sqrt_name()}({self._print(base)})"
        if equal_valued(exp, -0.5):
            return f"1.0/{self._sqrt_name()}({self._print(base)})"
        return self._print_general_power(base, exp)


def _half_odd(exp) -> int | None:
    """n if ``exp`` is n + 1/2 (n > 0) or -(n + 1/2) (then -n) with 1 <= n <= MAX_PRODUCT_POWER, else None."""
    if not (exp.is_Rational and exp.q == 2):
        return None
    n = (abs(int(exp.p)) - 1) // 2
    if not 1 <= n <= MAX_PRODUCT_POWER:
        return None
    return n if exp > 0 else -n


class KernelCPrinter(_KernelPrinterRules, C99CodePrinter):
    """C99 printer for kernel expressions: ``KernelCPrinter({q1_1: "y[0]"}).doprint(expr)``.

    Math macros (M_PI, M_SQRT2, ...) are off: they are not ISO C99 and constants print as numbers anyway.
    ``settings`` are passed to ``C99CodePrinter``.
    """

    def __init__(self, symbol_map: Mapping[sympy.Symbol, str] | None = None, settings: dict | None = None):
        settings = dict(settings or {})
        settings.setdefault("math_macros", {})
        super().__init__(settings)
        self._init_symbol_map(symbol_map)

    def _sqrt_name(self) -> str:
        return "sqrt"

    def _print_general_power(self, base, exp) -> str:
        half = _half_odd(exp)
        if half is not None:  # x**(n + 1/2) = x**n sqrt(x): a sqrt and products instead of a pow() call
            factors = "*".join([self.parenthesize(base, _MUL)] * abs(half) + [f"sqrt({self._print(base)})"])
            return f"({factors})" if half > 0 else f"(1.0/({factors}))"
        return f"pow({self._print(base)}, {self._print(exp)})"

    def _print_nonfinite(self, value: float) -> str:
        if math.isnan(value):
            return "NAN"
        return "INFINITY" if value > 0 else "(-INFINITY)"


class KernelNumpyPrinter(_KernelPrinterRules, NumPyPrinter):
    """Python/numpy printer with the same rules: ``KernelNumpyPrinter({q1_1: "y[0]"}).doprint(expr)``.

    Emits scalar Python expressions that also work elementwise on arrays (functions print as ``numpy.sin``
    etc.; ``module_imports`` lists what they need). Usable as ``sympy.lambdify(args, exprs, modules="numpy",
    printer=KernelNumpyPrinter, cse=lambdify_cse)``; lambdify instantiates the class without arguments, so the
    symbol map is then empty and lambdify's own argument names are used. ``emit.render_numpy`` makes the numpy
    kernels this way, one function at a time, passing an instance to read ``module_imports`` afterwards.
    """

    def __init__(self, symbol_map: Mapping[sympy.Symbol, str] | None = None, settings: dict | None = None):
        super().__init__(dict(settings or {}))
        self._init_symbol_map(symbol_map)

    def _sqrt_name(self) -> str:
        return self._module_format(self._module + ".sqrt")

    def _print_Add(self, expr, order=None):
        # Python parses a + b + c + ... as a left-nested tree, one level per term, and its compiler recurses
        # on it: a sum of some thousands of terms (the quadrature kernel's kinetic part at n = 40) overflows
        # the compiler's recursion limit. Such sums print as parenthesised groups of ADD_GROUP terms.
        terms = self._as_ordered_terms(expr, order=order)
        if len(terms) <= ADD_GROUP_ABOVE:
            return super()._print_Add(expr, order=order)
        groups = [sympy.Add(*terms[k:k + ADD_GROUP], evaluate=False) for k in range(0, len(terms), ADD_GROUP)]
        return " + ".join(f"({super(KernelNumpyPrinter, self)._print_Add(g, order='none')})" for g in groups)

    def _print_general_power(self, base, exp) -> str:
        pow_prec = PRECEDENCE["Pow"]
        # non-strict on both sides: ** is right-associative and binds tighter than unary minus in Python
        return f"{self.parenthesize(base, pow_prec)}**{self.parenthesize(exp, pow_prec)}"

    def _print_nonfinite(self, value: float) -> str:
        if math.isnan(value):
            return self._module_format(self._module + ".nan")
        inf = self._module_format(self._module + ".inf")
        return inf if value > 0 else f"(-{inf})"


def cse_assignments(
    exprs: Sequence[sympy.Expr], symbol_prefix: str = "t"
) -> tuple[list[tuple[sympy.Symbol, sympy.Expr]], list[sympy.Expr]]:
    """One CSE pass over all ``exprs`` together: (temporaries in evaluation order, reduced expressions).

    Uses ``sympy.cse(order='none')`` (the canonical order costs minutes on large systems) with temporaries from
    ``numbered_symbols(symbol_prefix)`` (t0, t1, ...; names already used in ``exprs`` are skipped). The result
    depends only on the expressions, not on PYTHONHASHSEED: SymPy keeps Add/Mul arguments sorted by structure,
    and ``order='none'`` walks those arguments as stored (tests check this across hash seeds).
    """
    exprs = [sympy.sympify(e) for e in exprs]
    replacements, reduced = sympy.cse(
        exprs, symbols=sympy.numbered_symbols(symbol_prefix), order="none", list=True
    )
    return list(replacements), list(reduced)


#: Above this many expressions the CSE pass matches identical subtrees only (sympy's tree_cse): the full
#: pass also factors common sub-sums and sub-products, which saves ~12 % of the operations but grows
#: quadratically in time (measured: n = 10 in 7 s full vs 4 s tree; n = 20 only tree stays under a minute).
FULL_CSE_LIMIT = 1500


def lambdify_cse(exprs, symbol_prefix: str = "t", full: bool | None = None, **assumptions):
    """The project's one CSE pass (``order='none'``): the ``cse=`` callable of ``sympy.lambdify`` and the pass of
    ``optimize``. Returns (replacements, reduced), the reduced expressions shaped like ``exprs``.

    ``full=None`` chooses by size: the full ``sympy.cse`` up to FULL_CSE_LIMIT expressions, identical subtrees
    only (sympy's ``tree_cse``) above. ``assumptions`` go to the temporaries (``real=True`` in ``optimize``).
    """
    symbols = sympy.numbered_symbols(symbol_prefix, **assumptions)
    if full is None:
        full = (len(exprs) if isinstance(exprs, (list, tuple)) else 1) <= FULL_CSE_LIMIT
    if full:
        return sympy.cse(exprs, symbols=symbols, order="none", list=False)
    from sympy.simplify.cse_main import tree_cse

    return tree_cse(list(exprs), symbols, opt_subs={}, order="none")  # (replacements, reduced list)


def count_ops(assignments: Iterable[tuple[sympy.Basic, sympy.Expr]]) -> int:
    """Operation count of a list of (lhs, rhs) assignments, e.g. CSE temporaries plus outputs.

    The sum over right-hand sides of ``sympy.count_ops(rhs)``: every binary +, -, *, / between operands (an
    n-term sum counts n - 1), each negation, each power (x**2 counts 1 although it prints as x*x), and each
    function call (sin, cos, sqrt, ...). Assigning itself and reading symbols cost nothing. It is a measure of
    expression size for reports and regressions, not a flop count of the compiled code.
    """
    return int(sum(sympy.count_ops(rhs, visual=False) for _lhs, rhs in assignments))
