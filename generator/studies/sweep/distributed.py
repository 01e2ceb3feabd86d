"""A sweep on Dask (``sweep --dask local`` or ``--dask ADDRESS``): the points in chunks, as ``dask.distributed``
tasks.

Why the compiled kernel travels to the workers: the client builds each kernel once (it has the compiler and, on a
miss, SymPy), reads the shared library's bytes and scatters them with the kernel's metadata to every worker. A
worker writes the library into its temporary folder, keyed by its sha256, loads it with ctypes
(``runtime.kernel.load_prebuilt``) and binds each point's parameters with numpy. So a worker needs the package and
numpy, no compiler, no SymPy, and no file system shared with the client. A named shared cache would work only
where every node mounts the same folder and has the same CPU flags the library was built for; shipping a few
hundred kB per kernel does not need either. (The client ships the portable build of the library,
``runtime.build.portable_library``: its AVX2 and baseline builds are chosen at run time, so it runs on any x86-64
node, where the client's own build is for the client's CPU alone.)

Why Dask and not Ray: the points are independent, short and numpy-only, which ``Client.submit`` and
``as_completed`` serve as they are; Dask's LocalCluster needs no daemon, its scheduler reschedules the tasks of a
dead worker, and ``dask[distributed]`` is a pure-Python install from the package index, as Ray's wheels are not on
every platform.

Results are bit for bit those of the in-process run: the same kernel and loops (their ISA builds agree bit for
bit), the same parameter arrays (numpy, on the same numbers) and the same integrator.
"""
from __future__ import annotations

import hashlib
import math
import tempfile
from pathlib import Path
from typing import Iterator

from ...files import write_atomic

#: Chunks per worker: enough to balance the load, few enough that a task's overhead (about a millisecond) stays a
#: small share of a chunk's runs.
CHUNKS_PER_WORKER = 8
MAX_CHUNK = 256

_LOADED: dict[str, object] = {}  # per worker process: sha256 -> RuntimeKernel


def _worker_kernel(meta: dict, library: bytes, digest: str):
    from ...runtime.kernel import load_prebuilt

    if digest not in _LOADED:
        folder = Path(tempfile.gettempdir()) / "beamgen-dask"
        folder.mkdir(exist_ok=True)
        path = folder / f"{meta['kernel']}-{digest[:16]}.so"
        if not path.is_file():
            write_atomic(path, library, mode=0o755)
        _LOADED[digest] = load_prebuilt(meta, path)
    return _LOADED[digest]


_KERNELS: dict[tuple, object] = {}  # per worker process: the kernels (and bound parameters) of a payload


def run_chunk(points: list, run: dict, payload: dict) -> list[dict]:
    """A task: the rows of some points, on a worker, with the kernels of ``payload`` ({structure: (meta, library
    bytes, their sha256)}, hashed once by the client).
    The worker keeps the loaded kernels and their parameter arrays between tasks of the same payload: binding a
    scene's parameters costs tens of milliseconds, a point about two."""
    from .point import Kernels, run_points

    key = tuple(sorted((str(k), v[2]) for k, v in payload.items()))
    if key not in _KERNELS:
        _KERNELS[key] = Kernels(loader=lambda structure: _worker_kernel(*payload[structure]))
    kernels = _KERNELS[key]
    return run_points(points, kernels, run)


def dask_available() -> bool:
    """Whether dask.distributed is installed (the ``dask`` extra)."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def client_for(address: str):
    """A Client of a LocalCluster (``local``: one single-threaded worker process per core) or of a scheduler."""
    from distributed import Client, LocalCluster

    from .point import default_workers

    if address == "local":
        cluster = LocalCluster(n_workers=default_workers(), threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=50)
        return Client(cluster), cluster
    return Client(address), None


def run_on_dask(todo: list, run: dict, address, kernels) -> Iterator[list[dict]]:
    """The rows of the points ``todo`` computed on Dask (``address``: ``local``, a scheduler's address, or a Client
    of the caller's), a chunk's rows at a time as each finishes. The scheduler reruns the tasks of a worker that
    dies."""
    from distributed import Client, as_completed

    from ...runtime import build

    if not todo:
        return
    if isinstance(address, Client):
        client, cluster, own = address, None, False
    else:
        (client, cluster), own = client_for(address), True
    try:
        payload = {}
        for p in todo:
            if p.structure not in payload:
                kernel = kernels.kernel(p)
                library = build.portable_library(kernel.library._name).read_bytes()
                payload[p.structure] = (kernel.meta, library, hashlib.sha256(library).hexdigest())
        # one object under a fresh key (a dict would scatter under its own keys, which repeat between sweeps)
        [shared] = client.scatter([payload], broadcast=True, hash=False)
        workers = max(1, len(client.scheduler_info()["workers"]))
        size = max(1, min(MAX_CHUNK, math.ceil(len(todo) / (workers * CHUNKS_PER_WORKER))))
        futures = [client.submit(run_chunk, todo[k:k + size], run, shared, pure=False)
                   for k in range(0, len(todo), size)]
        for future in as_completed(futures):
            yield future.result()
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
