"""Many runs of one C kernel in one call into its compiled loop: ``<prefix>_batch`` (generator/runtime/c/
beamgen_batch.h) integrates each run from rest on its output grid and reduces it in C to what a sweep's row holds,
with the decisions of :func:`generator.runtime.simulate.run` (the failure checks, the divergence bound, the slope
limit) made in the same order on the same numbers, so the numbers are those of ``run`` bit for bit. Python builds
no arrays per run: it passes the addresses of each run's motion program, parameters and output grid.
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..contract import is_spatial
from ..errors import InputError
from ..names import COMPILED_INTEGRATORS
from .abi import ADDRESS, address, c_function
from .integrators import RETURN_CODES, STATS_KEYS
from .kernel import RuntimeKernel
from .simulate import diverged_message, slope_message

#: numbers per run in the summary, and their offsets (BEAMGEN_SUMMARY and BEAMGEN_S_* of beamgen_batch.h)
SUMMARY = 18
VERDICT, CODE, T_FAILED, ROWS, PEAK, T_PEAK, U2_END, MAX_U1, SLOPE, STEEP, STATS = range(11)
LOOP_S, POINT_S = STATS + 6, STATS + 7
#: the loop argument of BG(batch) by integrator
LOOP_INDEX = {"native": 0, "rodas": 1}


@dataclass(frozen=True)
class Job:
    """One run: its motion program, parameter array and output grid (float64, C-contiguous, kept alive by the
    caller's caches; :func:`run_batch` refuses others, as it converts nothing), the deflection bound that counts
    as diverged, and the slope table of a kernel with a slope limit (``simulate.slope_table``), else None."""

    program: np.ndarray
    par: np.ndarray
    t_out: np.ndarray
    bound: float
    slopes: np.ndarray | None = None


def batchable(kernel: RuntimeKernel, integrator: str) -> bool:
    """Whether runs of ``kernel`` with ``integrator`` can go through BG(batch): a C kernel and a compiled loop,
    and not the 3-D exact kernel, whose slope limit takes both slopes (simulate.first_steep; BG(batch) checks
    u2,x alone), so its runs go one by one."""
    spatial_limit = is_spatial(kernel.meta["counts"]) and bool((kernel.meta.get("quadrature") or {}).get("slope_limit"))
    return (kernel.backend == "c" and kernel.library is not None and integrator in COMPILED_INTEGRATORS
            and not spatial_limit)


def _entry(kernel: RuntimeKernel):
    if "batch" not in kernel.bound:  # bound once per kernel, as simulate's entry points
        kernel.bound["batch"] = c_function(kernel.library, f"{kernel.prefix}_batch", [
            ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_long,
            ADDRESS, ADDRESS, ADDRESS, ADDRESS, ADDRESS, ADDRESS,  # motion, par, t_out (pointers), n_out, bound, slopes
            ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_double, ADDRESS,  # nodes, mu1, mu2, limit, summary
        ], ctypes.c_int)
    return kernel.bound["batch"]


def run_batch(kernel: RuntimeKernel, jobs: Sequence[Job], integrator: str, rtol: float, atol: float,
              max_steps: int = 10_000_000) -> np.ndarray:
    """The summaries (len(jobs) x :data:`SUMMARY`) of ``jobs`` run one after another in one C call (which releases
    the GIL). The options are checked by the caller (``simulate.check_run``); read a row with :func:`outcome`.
    Each job's arrays are checked against the kernel first (InputError naming the job and the array): C reads
    them by address, each run's parameters and slope table to the kernel's lengths, its program and grid to
    the lengths they state."""
    if not batchable(kernel, integrator):
        raise InputError(f"integrator: {integrator} on a {kernel.backend} kernel has no compiled batch")
    k = len(jobs)
    summary = np.empty((max(k, 1), SUMMARY))
    if not k:
        return summary[:0]
    quad = kernel.meta.get("quadrature") or {}
    limited = bool(quad.get("slope_limit")) and jobs[0].slopes is not None
    mu1, mu2 = int(kernel.meta["counts"][0]), int(kernel.meta["counts"][1])
    nodes = int(jobs[0].slopes.shape[0]) if limited else 0
    pointers = np.empty((4, k), dtype=np.uintp)  # motion, par, t_out, slopes: each run's arrays by address
    n_out = np.empty(k, dtype=np.intc)
    bound = np.empty(k)
    n_par = kernel.sizes.parameters
    for i, job in enumerate(jobs):
        owner = f"{kernel.prefix}_batch job {i}"
        pointers[0, i] = address(job.program, "program", (None,), owner)
        if job.program.size < 2 or job.program[1] != job.program.size:  # C reads as far as mp[1] says
            raise InputError(f"program: {owner} takes a motion program whose length mp[1] is its size, "
                             f"{job.program.size}")
        pointers[1, i] = address(job.par, "par", (n_par,), owner)  # none: a 0-entry array's pointer is valid
        pointers[2, i] = address(job.t_out, "t_out", (None,), owner)
        if limited and job.slopes is not None:
            pointers[3, i] = address(job.slopes, "slopes", (nodes, mu2), owner)
        else:
            pointers[3, i] = 0
        n_out[i] = len(job.t_out)
        bound[i] = job.bound
    code = _entry(kernel)(kernel.states, LOOP_INDEX[integrator], k, float(rtol), float(atol), int(max_steps),
                          pointers[0].ctypes.data, pointers[1].ctypes.data, pointers[2].ctypes.data,
                          n_out.ctypes.data, bound.ctypes.data, pointers[3].ctypes.data if limited else None,
                          nodes, mu1, mu2, float(quad.get("slope_limit") or 0.0), summary.ctypes.data)
    if code != 0:
        raise RuntimeError(f"{kernel.prefix}_batch: {RETURN_CODES.get(code, code)}")
    return summary


def outcome(kernel: RuntimeKernel, s: Sequence[float], bound: float) -> dict:
    """A run's summary row as ``run`` reports it: ok, message (with the time it stopped, as a sweep's row has
    it), the rows kept, peak_abs_u2, peak_u2 (u2 there, signed), t_peak, u2_end, max_abs_u1 (where rows were
    kept), stats, loop_s."""
    verdict, code = int(s[VERDICT]), int(s[CODE])
    out: dict = {"ok": verdict == 0, "rows": int(s[ROWS]), "loop_s": s[LOOP_S], "point_s": s[POINT_S],
                 "stats": {name: int(v) for name, v in zip(STATS_KEYS[:5], s[STATS:STATS + 5], strict=True)}}
    if verdict == 0:
        out["message"] = ""
    else:
        message = (RETURN_CODES.get(code, f"unknown code {code}"), "non-finite output", diverged_message(bound),
                   None)[verdict - 1] or slope_message(kernel.meta, s[SLOPE], bool(s[STEEP]))
        out["message"] = f"{message} (at t = {s[T_FAILED]:g} s)"
    if out["rows"]:
        out.update(peak_abs_u2=abs(s[PEAK]), peak_u2=s[PEAK], t_peak=s[T_PEAK], u2_end=s[U2_END],
                   max_abs_u1=s[MAX_U1])
    return out
