"""Emit the tables form of a kernel (``tables``): C and numpy sources from jinja2 templates.

The tables are data: the templates lay them out as static arrays (C) or tuples (numpy), and the loops that
walk them are the same for every method and mode count. The numpy source delegates the walking to
``generator.runtime.tables_numpy`` (numpy only), so a ready kernel still imports neither SymPy nor jinja2.
"""
from __future__ import annotations

import json

from .templating import double_literal
from .tables import Table, TablesProgram

PER_LINE = 16


def _ints(values: list[int]) -> str:
    values = list(values) or [0]
    lines = [", ".join(str(v) for v in values[i:i + PER_LINE]) for i in range(0, len(values), PER_LINE)]
    return "    " + ",\n    ".join(lines)


def _doubles(values: list[float]) -> str:
    values = list(values) or [0.0]
    lines = [", ".join(double_literal(v) for v in values[i:i + PER_LINE // 2])
             for i in range(0, len(values), PER_LINE // 2)]
    return "    " + ",\n    ".join(lines)


def _table_arrays(name: str, tab: Table, general: bool) -> list[dict]:
    arrays = [
        {"name": f"{name}_start", "ctype": "int", "values": tab.start},
        {"name": f"{name}_slot", "ctype": "int", "values": tab.slots},
        {"name": f"{name}_coef", "ctype": "double", "values": tab.coef},
        {"name": f"{name}_var", "ctype": "int", "values": tab.var},
    ]
    if general:
        arrays.append({"name": f"{name}_param", "ctype": "int", "values": tab.param})
    return arrays


def _arrays(prog: TablesProgram) -> list[dict]:
    arrays = _table_arrays("dyn", prog.dyn, prog.general)
    arrays += _table_arrays("out", prog.out, prog.general) + _table_arrays("energy", prog.energy, prog.general)
    arrays += [
        {"name": "f_slot", "ctype": "int", "values": prog.f_slot},
        {"name": "minv_start", "ctype": "int", "values": prog.minv_start},
        {"name": "minv_col", "ctype": "int", "values": prog.minv_col},
        {"name": "target", "ctype": "int", "values": prog.target},
        {"name": "pair_row", "ctype": "int", "values": prog.pair_row},
        {"name": "pair_aux", "ctype": "int", "values": prog.pair_aux},
        {"name": "pair_slot", "ctype": "int", "values": prog.pair_slot},
        {"name": "col_lo", "ctype": "int", "values": prog.col_lo},
        {"name": "col_hi", "ctype": "int", "values": prog.col_hi},
    ]
    if prog.general:
        arrays.append({"name": "minv_param", "ctype": "int", "values": prog.minv_param})
    else:
        arrays.append({"name": "minv_value", "ctype": "double", "values": prog.minv_value})
    for a in arrays:
        a["size"] = max(1, len(a["values"]))
        a["body"] = _doubles(a["values"]) if a["ctype"] == "double" else _ints(a["values"])
    return arrays


def _table_call(prefix: str, name: str, tab: Table, general: bool) -> dict:
    """What the template needs to walk one table, with the C expression of term t's coefficient."""
    coef = f"{prefix}_{name}_coef[t]"
    if general:
        param = f"{prefix}_{name}_param[t]"
        coef += f" * ({param} < 0 ? 1.0 : par[{param}])" if tab.unit_terms else f" * par[{param}]"
    return {"name": name, "degree": tab.degree, "coef": coef, "rows": len(tab.slots), "terms": tab.terms}


def render_c(prog: TablesProgram, prefix: str, header: dict, docs: dict[str, str], templates) -> str:
    small = []
    for name, tab, needs in (("out", prog.out, prog.out_needs_aux), ("energy", prog.energy, prog.energy_needs_aux)):
        call = _table_call(prefix, name, tab, prog.general)
        call.update(doc=docs[name], needs_aux=needs)
        small.append(call)
    dyn = _table_call(prefix, "dyn", prog.dyn, prog.general)
    minv = f"par[{prefix}_minv_param[e]]" if prog.general else f"{prefix}_minv_value[e]"
    return templates.get_template("c/kernel/tables.c.j2").render(
        header=header, prefix=prefix, n=prog.n, nx=len(prog.layout), one=prog.one, aux_rows=prog.aux_rows,
        dyn_rows=len(prog.dyn.slots), npairs=len(prog.pair_row), npartials=prog.partials_size,
        arrays=_arrays(prog), dyn=dyn, tables=[dyn] + small, minv=minv, small=small, doc=docs,
        inputs=prog.one - 2 * prog.n, outputs=len(prog.out.slots),
        fixed_states=None,  # a fixed-size loop made the tables runs slower, not faster (measured at n = 10)
    )


def tables_spec(prog: TablesProgram) -> dict:
    """The tables as plain lists (the numpy kernel's data)."""
    def tab(t: Table) -> dict:
        return {"degree": t.degree, "slots": t.slots, "start": t.start, "coef": t.coef, "param": t.param,
                "var": t.var}

    return {
        "n": prog.n, "nx": len(prog.layout), "one": prog.one, "aux_rows": prog.aux_rows, "levels": prog.levels,
        "dyn": tab(prog.dyn), "out": tab(prog.out), "energy": tab(prog.energy),
        "out_needs_aux": prog.out_needs_aux, "energy_needs_aux": prog.energy_needs_aux,
        "f_slot": prog.f_slot, "minv_start": prog.minv_start, "minv_col": prog.minv_col,
        "minv_param": prog.minv_param, "minv_value": prog.minv_value, "target": prog.target,
        "pair_row": prog.pair_row, "pair_aux": prog.pair_aux, "pair_slot": prog.pair_slot,
        "partials_size": prog.partials_size, "general": prog.general,
    }


def render_numpy(prog: TablesProgram, header: dict, meta: dict, docs: dict[str, str], templates) -> str:
    return templates.get_template("numpy/tables.py.j2").render(
        header=header,
        meta="json.loads(" + repr(json.dumps(meta, sort_keys=True)) + ")",
        tables="json.loads(" + repr(json.dumps(tables_spec(prog), sort_keys=True)) + ")",
        docs=docs,
    )
