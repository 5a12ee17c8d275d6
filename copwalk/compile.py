"""numba's cache, seen from outside: whether it is cold for a command, about how long the compile will take,
the notice printed before it, and compiling every kernel ahead of time (``copwalk compile``).

The kernels fall into groups that the commands need (:data:`GROUPS`, :data:`COMMAND_GROUPS`). A group
is warm when numba's index file (``<module>.<kernel>-<line>.py311.nbi``) of each of its entry kernels
exists in the cache folder and is not older than the kernel's source file (numba discards an index
whose source changed). Finding the folder imports neither numba nor numpy: it is the folder that
copwalk's kernels are cached in (:class:`copwalk.core.jit.CoreCacheLocator`: ``$NUMBA_CACHE_DIR``,
else one named after a hash of the core sources under ``~/.cache/copwalk/numba``), plus numba's own
subfolder for the core directory. A cold command arms a listener on numba's ``numba:compile`` event, which fires only on a
real compile (never on a cache load), and prints the notice once, just before the first compile.
"""

from __future__ import annotations

import hashlib
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

CORE = Path(__file__).resolve().parent / "core"


@dataclass(frozen=True)
class KernelGroup:
    name: str
    what: str
    markers: tuple[tuple[str, str], ...]  # (core module, kernel): the entry kernels Python calls
    seconds: float  # measured CPU seconds to compile the group cold (benchmarks/bench_compile.py)


# Seconds: CPU time of a cold compile on the 2-core reference machine (benchmarks/bench_compile.py,
# 2026-12-21: config 6.4 s, poincare 27.9 s, simulate 63.7 s in all; each group the difference of two
# commands; rough, 2026-12-24: 19.7 s after model and reduced on the machine loaded 1.4-1.6x, the other
# groups' ratio then; with law 1's compiled batch, core/rough_groups.py, 33.6 s after model 10.0 s and
# reduced 42.0 s, ratio 1.9x, machine quiet); hybrid, 2026-12-25, one loop for plain and tangent runs:
# simulate 100.4 s cold at load about 2, then 80.5 s against poincare's 24.6 s (bench_compile, load about
# 1.5, 2026-12-25: 56 s); rough with law 2's compiled batch,
# core/rough_cheb_groups.py, 2026-12-25: copwalk compile's rough group 27.7 -> 43.8 s at load about 2,
# so 18 + 16 s; law 2's step for an interpolated table's rows, zd_cheb_table.ChebRows, the morning of
# 2026-12-25: 49.1 -> 69.2 s, d2957cb against this tree back to back, so 54 s); the notice rounds their sum.
GROUPS = (
    KernelGroup("model", "the biped's dynamics, impact and path checks",
                (("biped", "dynamics_terms"), ("biped", "swing_heights"), ("impact", "impact_matrix")), 6.0),
    KernelGroup("reduced", "the zero dynamics and the return map (poincare)",
                (("zd_table", "build_table"), ("zd_laws", "_batch_track"), ("zd_laws", "_run_track")), 22.0),
    KernelGroup("hybrid", "the full-order closed loop and its variational equations (simulate, --full-order)",
                (("hybrid", "_simulate_steps"), ("impact", "impact_report"), ("impact", "impact_jacobian")), 56.0),
    KernelGroup("rough", "the reduced rough-ground map, its closed form and batches (mfpt with mfpt.model=reduced)",
                (("rough_landing", "landing_kernel"), ("zd_affine", "path_record"), ("zd_affine", "verdict"),
                 ("rough_groups", "affine_groups"), ("rough_cheb_groups", "cheb_groups")), 54.0),
)
GROUP = {g.name: g for g in GROUPS}
# which groups each command compiles (poincare does not touch the hybrid integrator: a test pins it)
COMMAND_GROUPS = {
    "config": ("model",),
    "poincare": ("model", "reduced"),
    "poincare --full-order": ("model", "reduced", "hybrid"),
    "simulate": ("model", "reduced", "hybrid"),
    "sweep": ("model", "reduced", "hybrid"),
    "plot": ("model",),
    "plot --paper": ("model", "reduced", "hybrid"),
}
NOTICE = "compiling copwalk's numerical kernels (once, about {seconds} s)…"


# ---- where numba keeps copwalk's kernels --------------------------------------------------------


def _core_source_hash(core: Path = CORE) -> str:
    """The same hash as :func:`copwalk.core._core_source_hash` (a test pins that they agree)."""
    digest = hashlib.sha256()
    for path in sorted(core.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    """The folder :class:`copwalk.core.jit.CoreCacheLocator` caches the kernels in (the same as
    :func:`copwalk.core.cache_root` without ``NUMBA_CACHE_DIR``; a test pins that they agree)."""
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        return Path(env)
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "copwalk" / "numba" / _core_source_hash()


def cache_folder() -> Path:
    """numba's folder for the core's kernels: ``<root>/core_<sha1 of the core directory>``."""
    import copwalk

    core = os.path.dirname(os.path.abspath(os.path.join(os.path.dirname(copwalk.__file__), "core", "biped.py")))
    return cache_root() / f"{os.path.basename(core)}_{hashlib.sha1(core.encode()).hexdigest()}"


def _defined(module: str, kernel: str) -> bool:
    try:
        return f"\ndef {kernel}(" in (CORE / f"{module}.py").read_text(encoding="utf-8")
    except OSError:
        return False


def _marker_warm(folder: Path, module: str, kernel: str) -> bool:
    tag = f"py{sys.version_info[0]}{sys.version_info[1]}{getattr(sys, 'abiflags', '')}"
    source = CORE / f"{module}.py"
    try:
        src_mtime = source.stat().st_mtime
    except OSError:
        return True
    return any(idx.stat().st_mtime >= src_mtime for idx in folder.glob(f"{module}.{kernel}-*.{tag}.nbi"))


def cold_groups(names=None) -> list[KernelGroup]:
    """The groups (all, or those named) whose kernels numba would compile rather than load.

    A marker whose kernel no longer exists in the source (renamed by an edit) is ignored, so that it
    can never make a group look cold for ever; ``tests/test_compile.py`` fails on such a marker.
    """
    folder = cache_folder()
    groups = GROUPS if names is None else [GROUP[n] for n in names]
    cold = []
    for g in groups:
        markers = [(m, k) for m, k in g.markers if _defined(m, k)]
        if any(not _marker_warm(folder, m, k) for m, k in markers):
            cold.append(g)
    return cold


def estimate(groups) -> int:
    """The notice's N: the groups' measured seconds, rounded to 5 s (at least 5)."""
    total = sum(g.seconds for g in groups)
    return max(5, int(5 * round(total / 5)))


# ---- the notice ---------------------------------------------------------------------------------

_ARMED: list = []


def notice_enabled() -> bool:
    """False when ``COPWALK_COMPILE_NOTICE`` is ``0`` (scripts that read stderr; the test suite)."""
    return os.environ.get("COPWALK_COMPILE_NOTICE", "1").strip().lower() not in ("0", "no", "false", "off")


def arm_notice(command: str, stream=None) -> bool:
    """Print :data:`NOTICE` on stderr just before the next kernel compile of this process, if the
    groups that ``command`` (a key of :data:`COMMAND_GROUPS`) needs are cold. Returns whether armed."""
    if not notice_enabled():
        return False
    cold = cold_groups(COMMAND_GROUPS.get(command, ()))
    if not cold or _ARMED:
        return False
    from numba.core import event

    message = NOTICE.format(seconds=estimate(cold))

    class _Notice(event.Listener):
        done = False

        def on_start(self, ev):
            if not self.done:
                self.done = True
                out = stream if stream is not None else sys.stderr
                print(message, file=out, flush=True)

        def on_end(self, ev):
            pass

    listener = _Notice()
    event.register("numba:compile", listener)
    _ARMED.append(listener)
    return True


def disarm_notice() -> None:
    """Remove the listener of :func:`arm_notice` (tests; a command's process just ends)."""
    from numba.core import event

    while _ARMED:
        event.unregister("numba:compile", _ARMED.pop())


# ---- compiling ahead of time --------------------------------------------------------------------


def _workload(name: str):
    """A small run that calls every kernel of the group with the signatures the commands use."""
    from copwalk.config import load_config

    fast = {"analysis.grid": 100, "analysis.phase_curves": 2, "analysis.map_samples": 4}

    if name == "model":
        def run():
            from copwalk.problem import Problem
            from copwalk.problem.model import Biped

            cfg = load_config()
            Problem.from_config(cfg)
            robot = Biped.from_config(cfg)
            q, dq = cfg.path.q_end_rad, cfg.path.dq_end_rad
            robot.mass_matrix(q), robot.bias(q, dq), robot.impact(q, dq), robot.joint_positions(q)
    elif name == "reduced":
        def run():
            from copwalk.analysis.poincare import analyse
            from copwalk.problem.laws import LAWS

            for law in LAWS:  # every registered law's zero-dynamics entries
                analyse(load_config(None, {**fast, "control.law": law}))
    elif name == "rough":
        def run():
            from copwalk.analysis.mfpt import build_chain
            from copwalk.problem.laws import LAWS

            for law in LAWS:  # the landing's kernel takes the law's closed-loop tag; law 1 the closed form
                build_chain(load_config(None, {**fast, "control.law": law, "mfpt.model": "reduced",
                                                "control.correction": "bezier", "terrain.distribution": "normal",
                                                "terrain.sigma": 0.006, "mfpt.bins": 10, "mfpt.samples": 2}))
    elif name == "hybrid":
        def run():
            from copwalk.analysis.simulate import simulate
            from copwalk.problem.laws import LAWS

            from copwalk.analysis.floquet import floquet

            for law in LAWS:  # every registered law's closed loop (one for the core laws, one per law outside core)
                cfg = load_config(None, {**fast, "control.law": law, "sim.steps": 1})
                simulate(cfg)
                floquet(cfg)  # the tangent specialisation of the loop: --full-order, the GSN
    else:
        raise ValueError(f"no kernel group {name!r}")
    return run


def compile_groups(names=None, progress=None) -> list[tuple[str, str, float]]:
    """Compile (or load from the cache) every kernel of the groups, in order; returns and reports
    through ``progress(name, how, cpu_seconds)`` whether each was ``compiled`` or ``loaded``."""
    import resource

    def cpu() -> float:
        r = resource.getrusage(resource.RUSAGE_SELF)
        return r.ru_utime + r.ru_stime

    groups = GROUPS if names is None else [GROUP[n] for n in names]
    done = []
    for g in groups:
        how = "compiled" if g in cold_groups([g.name]) else "loaded"
        t0 = cpu()
        _workload(g.name)()
        seconds = cpu() - t0
        done.append((g.name, how, seconds))
        if progress is not None:
            progress(g, how, seconds)
    return done


def timed(fn, *args, **kwargs):
    """(result, CPU seconds, wall seconds) of one call: benchmarks' helper."""
    import resource

    r0 = resource.getrusage(resource.RUSAGE_SELF)
    w0 = time.perf_counter()
    out = fn(*args, **kwargs)
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    return out, (r1.ru_utime + r1.ru_stime) - (r0.ru_utime + r0.ru_stime), time.perf_counter() - w0
