"""export-fmu: one FMU (FMI 2.0 or 3.0, model exchange and co-simulation) of a scene's kernel.

The FMU's C source is one translation unit: the kernel's source as generated (its functions and the compiled time
loops of generator/runtime/c), the FMU's data (the kernel's parameter array, the scene's motion program, the
parameters' layout) and the FMI functions (templates/fmu, around generator/fmu/c/beamfmu_model.h). It is built by
``runtime.build.build_library`` like a kernel (linked with the cached loop objects): for this machine's CPU by
default, as the kernel is (so it links the loop objects the kernel's build made; a build for AVX2 alone refuses to
instantiate on a CPU without it, with a message), or with ``portable`` in both ISA builds, one picked at run time.
It is packed with its sources, every header they include, and the FMI headers' licence.
"""
from __future__ import annotations

import hashlib
import io
import math
import re
import zipfile
from pathlib import Path

from ..errors import InputError
from ..names import DEFAULT_DT_OUT, DEFAULT_RTOL, check_choice
from ..paths import runtime_headers
from ..version import __version__
from . import description, variables

FMI_VERSIONS = (2, 3)
#: Where each FMI version puts the binary of this platform (FMI 2.0 section 2.4, FMI 3.0 section 2.5)
PLATFORM_DIR = {2: "linux64", 3: "x86_64-linux"}
FMU_C = Path(__file__).resolve().parent / "c"
HEADERS = Path(__file__).resolve().parent / "headers"
HEADER_FILES = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
                3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
LICENSE_FILE = "LICENSE-FMI-headers.txt"
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,63}$")


#: The options' field names as the API spells them; the command line passes its flags instead (cli/export_fmu.py)
API_FIELDS = {"out": "out", "fmi": "fmi", "kernel": "kernel", "portable": "portable"}


def check_fmi(value, field: str = "fmi") -> int:
    """The FMI major version, 2 or 3 (the API's ``fmi=``, the command line's ``--fmi``)."""
    if isinstance(value, bool) or value not in FMI_VERSIONS:
        raise InputError(f"{field}: 2 or 3 (FMI 2.0 or 3.0), got {value!r}")
    return int(value)


def check_out(field: str, out) -> Path:
    """The FMU's path: a file name ending in .fmu whose stem is a C identifier (the FMU's model identifier)."""
    path = Path(out)
    if path.suffix != ".fmu":
        raise InputError(f"{field}: the FMU's file must end in .fmu, got {str(out)!r}")
    if not _IDENTIFIER.match(path.stem):
        raise InputError(f"{field}: the file's name before .fmu is the FMU's model identifier and must be a C "
                         f"identifier (letters, digits, _; not a digit first), got {path.stem!r}")
    if path.is_dir():
        raise InputError(f"{field}: {str(out)!r} is a directory")
    if not path.parent.is_dir():
        raise InputError(f"{field}: the directory {str(path.parent)!r} does not exist")
    return path


def _doubles(values) -> str:
    from ..codegen.templating import double_literal

    def literal(v: float) -> str:
        if v in (math.inf, -math.inf):  # a first segment's start (motion programs): C's INFINITY
            return "INFINITY" if v > 0 else "-INFINITY"
        text = double_literal(v)
        if text is None:
            raise InputError("scene: a number of its motion or parameters is not a number")
        return text

    items = [literal(float(v)) for v in values] or ["0.0"]
    return "\n".join("    " + ", ".join(items[k:k + 6]) + "," for k in range(0, len(items), 6))


def _max_segments(program) -> int:
    """The most segments any channel of a motion program has (at least 3: a spin profile built from parameters)."""
    counts = [int(program[int(program[k])]) for k in (4, 5, 6) if program[k]]
    return max([3, *counts])


def choose_kernel(scene, method: str, counts, form: str, kernel: str, field: str = "kernel") -> bool:
    """Whether the FMU wraps the scene's specialised kernel (True) or the general one: as ``simulate --kernel``
    decides, except that auto passes over a specialised kernel without omega3_dot (a constant spin), which the
    FMU's input needs."""
    from ..pipeline import choose_specialize

    check_choice("kernel", kernel, field)
    if kernel == "specialised" and not scene.motion.uses_omega_dot:  # said before the kernel is built
        from ..contract import kernel_name, resolve_form, scene_features, scene_tag

        name = kernel_name(method, counts, scene_tag(scene), resolve_form(method, counts, form), scene_features(scene))
        variables.check_representable({"kernel": name, "inputs": ["omega3"]}, scene, field)
    if kernel != "auto":
        return kernel == "specialised"
    if not scene.motion.uses_omega_dot:
        return False
    return choose_specialize(scene, method, counts, form, "auto")


def render(scene, *, fmi: int = 2, method: str = "mixed", modes=None, counts=None, kernel: str = "auto",
           form: str = "auto", identifier: str = "beam", fields: dict | None = None) -> dict:
    """The FMU's files as {path in the archive: text}, and its variables (key "layout"), without building it."""
    from ..codegen.templating import environment
    from ..contract import check_fits
    from ..pipeline import _counts, kernel_sources, mode_counts
    from ..runtime.params import kernel_parameters

    fields = {**API_FIELDS, **(fields or {})}
    fmi = check_fmi(fmi, fields["fmi"])
    check_choice("method", method)
    check_choice("form", form)
    counts, _ = mode_counts(method, modes, counts)
    counts = _counts(method, scene.counts if counts is None else counts)
    variables.check_planar(scene)  # before any kernel is found or built
    specialize = choose_kernel(scene, method, counts, form, kernel, fields["kernel"])
    meta, sources, _ = kernel_sources(method, counts=counts, scene=scene, specialize=specialize, form=form)
    check_fits(meta, scene)
    layout = variables.layout(meta, scene, sources["c"], fields["kernel"])
    par = kernel_parameters(meta, scene)
    program = scene.motion.program()
    context = dict(model_identifier=identifier, kernel=meta["kernel"], scene=scene.name, version=__version__,
                   fmi=fmi, kernel_source=sources["c"], ny=layout.n_states, base=int(layout.base),
                   profile=layout.profile, np=len(layout.parameter_ids), npar=len(par),
                   max_segs=_max_segments(program), rtol=repr(DEFAULT_RTOL), nominal=repr(variables.NOMINAL), par=_doubles(par),
                   motion=_doubles(program), motion_len=len(program),
                   param_ids=", ".join(map(str, layout.parameter_ids)) or "0",
                   param_starts=", ".join(repr(float(v.start)) for v in layout.variables
                                          if v.causality == "parameter") or "0.0",
                   param_tunable=", ".join(str(int(t)) for t in layout.parameter_tunable) or "0")
    template = environment().get_template(f"fmu/fmi{fmi}.c.j2")
    draft = template.render(**context, guid="{}")
    digest = hashlib.sha256(draft.encode()).hexdigest()
    guid = "{" + f"{digest[:8]}-{digest[8:12]}-{digest[12:16]}-{digest[16:20]}-{digest[20:32]}" + "}"
    c_source = template.render(**context, guid=guid)
    what = (f"{scene.name}: the {meta['method']} method at {','.join(map(str, counts))} "
            f"({'specialised' if specialize else 'general'} kernel {meta['kernel']})")
    common = dict(model_name=f"beamgen {scene.name}", identifier=identifier, guid=guid,
                  description=f"a rotating flexible beam, {what}", tool=f"beamgen {__version__}",
                  t_end=scene.t_end, rtol=DEFAULT_RTOL, step=DEFAULT_DT_OUT)
    c_name = f"{identifier}.c"
    if fmi == 2:
        xml = description.fmi2(layout, sources=[c_name], **common)
    else:
        xml = description.fmi3(layout, time_vr=len(layout.variables), **common)
    files = {"modelDescription.xml": xml, f"sources/{c_name}": c_source}
    for header in sorted(runtime_headers().glob("*.h")):
        files[f"sources/{header.name}"] = header.read_text(encoding="utf-8")
    files["sources/beamfmu_model.h"] = (FMU_C / "beamfmu_model.h").read_text(encoding="utf-8")
    for name in HEADER_FILES[fmi]:
        files[f"sources/{name}"] = (HEADERS / name).read_text(encoding="utf-8")
    licence = (HEADERS / LICENSE_FILE).read_text(encoding="utf-8")
    files[f"sources/{LICENSE_FILE}"] = licence
    files[f"documentation/licenses/{LICENSE_FILE}" if fmi == 3 else f"documentation/{LICENSE_FILE}"] = licence
    if fmi == 3:
        files["sources/buildDescription.xml"] = _build_description(identifier, c_name)
    return {"files": files, "layout": layout, "meta": meta, "c_source": c_source, "guid": guid}


def _build_description(identifier: str, c_name: str) -> str:
    """FMI 3.0's sources/buildDescription.xml: one source file, the headers beside it."""
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<fmiBuildDescription fmiVersion="3.0">\n'
            f'  <BuildConfiguration modelIdentifier="{identifier}">\n'
            '    <SourceFileSet language="C99">\n'
            f'      <SourceFile name="{c_name}"/>\n'
            '      <IncludeDirectory name="."/>\n'
            '    </SourceFileSet>\n'
            '    <Library name="m"/>\n'
            '  </BuildConfiguration>\n'
            '</fmiBuildDescription>\n')


def build(c_source: str, identifier: str, portable: bool = False, cflags=None) -> Path:
    """The FMU's shared library, built (or found in the kernel cache) as a kernel is: for this CPU, or portable."""
    from ..runtime.build import build_library

    return build_library(c_source, f"fmu-{identifier}", cflags,
                         include_dirs=[runtime_headers(), FMU_C, HEADERS], portable=portable)


def pack(files: dict, library: Path, identifier: str, fmi: int) -> bytes:
    """The FMU archive: the same bytes for the same files (sorted, fixed times)."""
    members = dict(files)
    members[f"binaries/{PLATFORM_DIR[fmi]}/{identifier}.so"] = library.read_bytes()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name in sorted(members):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            data = members[name]
            archive.writestr(info, data.encode() if isinstance(data, str) else data)
    return buffer.getvalue()


def export_fmu(scene, out, *, fmi: int = 2, method: str = "mixed", modes=None, counts=None, kernel: str = "auto",
               form: str = "auto", portable: bool = False, fields: dict | None = None) -> Path:
    """Write the FMU of ``scene`` to ``out`` (a .fmu path; its stem is the model identifier) and return the path.
    ``fields`` names the options in errors (the command line passes its flags)."""
    from ..files import write_atomic
    from ..pipeline import _scene
    from ..runtime.build import BuildError

    fields = {**API_FIELDS, **(fields or {})}
    fmi = check_fmi(fmi, fields["fmi"])
    path = check_out(fields["out"], out)
    if not isinstance(portable, bool):
        raise InputError(f"{fields['portable']}: True or False, got {portable!r}")
    scene = _scene(scene)
    rendered = render(scene, fmi=fmi, method=method, modes=modes, counts=counts, kernel=kernel, form=form,
                      identifier=path.stem, fields=fields)
    try:
        library = build(rendered["c_source"], path.stem, portable)
    except BuildError as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"export-fmu: the FMU's C source does not build here ({first})") from None
    write_atomic(path, pack(rendered["files"], library, path.stem, fmi))
    return path
