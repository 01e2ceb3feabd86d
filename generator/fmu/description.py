"""modelDescription.xml of the beam's FMU, for FMI 2.0 and FMI 3.0, from its variables (:mod:`.variables`).

Written as text in a fixed order, so the same FMU gives the same bytes. The model structure lists every output
and derivative with the states and inputs it depends on, and the initial unknowns (the derivatives, the outputs,
the states computed from the scene's motion at the start time) without dependencies: each may depend on every
start value.
"""
from __future__ import annotations

from xml.sax.saxutils import quoteattr

from .variables import Layout

UNITS = (("m", {"m": 1}), ("m/s", {"m": 1, "s": -1}), ("m/s2", {"m": 1, "s": -2}), ("rad", {"rad": 1}),
         ("rad/s", {"rad": 1, "s": -1}), ("rad/s2", {"rad": 1, "s": -2}), ("s", {"s": 1}))


def _number(value: float) -> str:
    return repr(float(value))


def _units() -> list[str]:
    lines = ["  <UnitDefinitions>"]
    for name, base in UNITS:
        exps = " ".join(f'{k}="{v}"' for k, v in base.items())
        lines.append(f'    <Unit name="{name}"><BaseUnit {exps}/></Unit>')
    lines.append("  </UnitDefinitions>")
    return lines


def _experiment(t_end: float, rtol: float, step: float) -> str:
    return (f'  <DefaultExperiment startTime="0.0" stopTime="{_number(t_end)}" tolerance="{_number(rtol)}" '
            f'stepSize="{_number(step)}"/>')


def _attributes(v) -> str:
    parts = [f"name={quoteattr(v.name)}", f'valueReference="{v.vr}"', f"description={quoteattr(v.description)}",
             f'causality="{v.causality}"', f'variability="{v.variability}"']
    if v.initial is not None and v.causality != "input":
        parts.append(f'initial="{v.initial}"')
    return " ".join(parts)


def fmi2(layout: Layout, *, model_name: str, identifier: str, guid: str, description: str, tool: str,
         t_end: float, rtol: float, step: float, sources: list[str]) -> str:
    """modelDescription.xml for FMI 2.0 (model exchange and co-simulation in one FMU)."""
    files = "".join(f'<File name="{s}"/>' for s in sources)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="2.0" modelName={quoteattr(model_name)} guid="{guid}" '
             f'description={quoteattr(description)} generationTool={quoteattr(tool)} '
             'variableNamingConvention="flat" numberOfEventIndicators="0">',
             f'  <ModelExchange modelIdentifier="{identifier}" providesDirectionalDerivative="true" '
             'completedIntegratorStepNotNeeded="true">',
             f"    <SourceFiles>{files}</SourceFiles>",
             "  </ModelExchange>",
             f'  <CoSimulation modelIdentifier="{identifier}" canHandleVariableCommunicationStepSize="true" '
             'canInterpolateInputs="true" maxOutputDerivativeOrder="0" providesDirectionalDerivative="true">',
             f"    <SourceFiles>{files}</SourceFiles>",
             "  </CoSimulation>",
             *_units(),
             _experiment(t_end, rtol, step),
             "  <ModelVariables>"]
    for v in layout.variables:
        real = []
        if v.unit:
            real.append(f'unit="{v.unit}"')
        if v.nominal is not None:
            real.append(f'nominal="{_number(v.nominal)}"')
        if v.start is not None:
            real.append(f'start="{_number(v.start)}"')
        if v.derivative_of is not None:
            real.append(f'derivative="{v.derivative_of + 1}"')
        lines.append(f"    <ScalarVariable {_attributes(v)}><Real {' '.join(real)}/></ScalarVariable>"
                     .replace("<Real />", "<Real/>"))
    lines.append("  </ModelVariables>")

    def index(vr: int) -> int:
        return vr + 1  # the variables are listed in value-reference order

    def unknowns(deps: dict, indent: str = "      ") -> list[str]:
        return [f'{indent}<Unknown index="{index(u)}" dependencies="{" ".join(str(index(d)) for d in ds)}"/>'
                for u, ds in deps.items()]

    lines += ["  <ModelStructure>", "    <Outputs>", *unknowns(layout.outputs), "    </Outputs>",
              "    <Derivatives>", *unknowns(layout.derivatives), "    </Derivatives>", "    <InitialUnknowns>"]
    lines += [f'      <Unknown index="{index(vr)}"/>' for vr in initial_unknowns(layout)]
    lines += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def initial_unknowns(layout: Layout) -> list[int]:
    """The value references of the initial unknowns, ascending: every variable computed at initialisation that is
    not a parameter (the outputs, the derivatives and the states from the scene's motion)."""
    return [v.vr for v in layout.variables if v.initial == "calculated"]


def fmi3(layout: Layout, *, model_name: str, identifier: str, guid: str, description: str, tool: str,
         t_end: float, rtol: float, step: float, time_vr: int) -> str:
    """modelDescription.xml for FMI 3.0 (model exchange and co-simulation in one FMU)."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="3.0" modelName={quoteattr(model_name)} instantiationToken="{guid}" '
             f'description={quoteattr(description)} generationTool={quoteattr(tool)} '
             'variableNamingConvention="flat">',
             f'  <ModelExchange modelIdentifier="{identifier}" providesDirectionalDerivatives="true" '
             'needsCompletedIntegratorStep="false"/>',
             f'  <CoSimulation modelIdentifier="{identifier}" canHandleVariableCommunicationStepSize="true" '
             'providesDirectionalDerivatives="true" maxOutputDerivativeOrder="0"/>',
             *_units(),
             _experiment(t_end, rtol, step),
             "  <ModelVariables>",
             f'    <Float64 name="time" valueReference="{time_vr}" causality="independent" variability="continuous" '
             'description="simulation time" unit="s"/>']
    for v in layout.variables:
        extra = []
        if v.unit:
            extra.append(f'unit="{v.unit}"')
        if v.nominal is not None:
            extra.append(f'nominal="{_number(v.nominal)}"')
        if v.start is not None:
            extra.append(f'start="{_number(v.start)}"')
        if v.derivative_of is not None:
            extra.append(f'derivative="{v.derivative_of}"')
        lines.append(f"    <Float64 {_attributes(v)} {' '.join(extra)}/>".replace(" />", "/>"))
    lines.append("  </ModelVariables>")
    lines.append("  <ModelStructure>")
    for tag, deps in (("Output", layout.outputs), ("ContinuousStateDerivative", layout.derivatives)):
        for u, ds in deps.items():
            lines.append(f'    <{tag} valueReference="{u}" dependencies="{" ".join(map(str, ds))}"/>')
    lines += [f'    <InitialUnknown valueReference="{vr}"/>' for vr in initial_unknowns(layout)]
    lines += ["  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)
