"""Independent units of work (a training run, an evaluation cell, a noise setting) mapped
over this process, a pool of local processes or threads, or Ray tasks on a cluster.

`dispatch(fn, units, names, placement)` is the one place that decides where a unit runs:

| `Placement`          | where                                                           |
|----------------------|-----------------------------------------------------------------|
| `jobs=1` (default)   | one unit after another in this process (no pool, no Ray import) |
| `jobs=N`             | N local worker processes (spawned), or N threads for units whose |
|                      | work is a child process of its own (`in_threads`)               |
| `ray=ADDRESS`        | one Ray task per unit (`num_cpus` CPUs each), scheduled by Ray  |

`ray` is `local` (start a Ray instance on this machine, `ray.init(address="local")`), `auto`
(join the running cluster: `RAY_ADDRESS`, else the instance on this machine) or a
cluster's address (`HEAD:6379`, `ray://HEAD:10001`). Where Ray is already initialised (a
caller's `ray.init`), the tasks join that instance and it is left running; an instance
this module starts it shuts down when the units are done.

A Ray worker must import the caller's pegrl, not another copy: every task runs with the
runtime environment `runtime_env()` (PYTHONPATH led by the folder the caller's pegrl was
imported from, and the caller's `FORWARDED_ENV` settings). On a cluster, every node needs
pegrl at that path (a shared checkout) or installed (`pip install 'pegrl[ray]'`).

The results do not depend on where a unit ran: a unit carries everything that decides
its numbers (recipe, seeds from the recipe or the unit's name), and every unit function
sets its own torch threads. Results come back to this process, which writes every file:
`on_result(i, result)` runs here as each unit ends (in the order they end), and the
returned list is in the units' order.

A unit that raises stops the dispatch with one line naming it (`PegrlError`: exit 2 from
the CLI); units not started are cancelled, Ray tasks in flight are cancelled (a
KeyboardInterrupt in the task), local units in flight finish. Ctrl-C (or an `on_result`
that raises KeyboardInterrupt: the ablation driver's answer to an interrupted run) does
the same, then waits for the units in flight (their results still reach `on_result`; a
second Ctrl-C stops the wait) and raises KeyboardInterrupt. Progress
(`pegrl.core.progress.Progress`) counts the finished units.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from pegrl.core.progress import Progress
from pegrl.errors import PegrlError

U = TypeVar("U")
R = TypeVar("R")

RAY_LOCAL = "local"
"""`--ray local`: a Ray instance started on this machine."""
RAY_AUTO = "auto"
"""`--ray auto`: the running cluster (RAY_ADDRESS, else the instance on this machine)."""
FORWARDED_ENV = ("MUJOCO_GL", "WANDB_MODE", "PEGRL_MODELS_DIR", "PEGRL_BLOCK_TRITON")
"""The caller's environment settings a Ray worker gets too (where set)."""
RAY_EXTRA = "pip install 'pegrl[ray]'"


@dataclass(frozen=True)
class Placement:
    """Where the units run (see the module table)."""

    jobs: int = 1
    """Units at a time on this machine (1: one after another in this process)."""
    ray: str | None = None
    """None: this machine; `local`, `auto` or a cluster address: one Ray task per unit."""
    num_cpus: float = 1.0
    """CPUs Ray reserves for each task."""

    def __post_init__(self) -> None:
        if self.jobs < 1:
            raise PegrlError(f"--jobs {self.jobs}: must be >= 1")
        if self.ray is not None and self.jobs != 1:
            raise PegrlError("--jobs is for this machine, --ray for Ray (which schedules): one")
        if self.ray is not None and not self.ray.strip():
            raise PegrlError("--ray needs local, auto or a cluster address (HEAD:6379)")

    def describe(self) -> str:
        """Where, in a few words (for the command line)."""
        if self.ray is not None:
            return f"Ray ({self.ray})"
        return "this process" if self.jobs == 1 else f"{self.jobs} local workers"


HERE = Placement()
"""One unit after another in this process: every command's default."""


def placement_of(jobs: int = 1, ray: str | None = None) -> Placement:
    """The placement of a command's `--jobs` / `--ray` options."""
    return Placement(jobs=jobs, ray=ray)


def pegrl_root() -> Path:
    """The folder that holds the `pegrl` package this process imported (a checkout's root,
    or site-packages)."""
    return Path(__file__).resolve().parents[2]


def runtime_env() -> dict[str, Any]:
    """The Ray runtime environment of every task: the caller's pegrl first on PYTHONPATH
    (a Ray worker on this machine imports the very code the caller runs; on another node
    the path is skipped where absent and the installed pegrl is imported), and the
    caller's `FORWARDED_ENV` settings."""
    path = [str(pegrl_root())]
    if os.environ.get("PYTHONPATH"):
        path.append(os.environ["PYTHONPATH"])
    env = {"PYTHONPATH": os.pathsep.join(path)}
    env.update({k: os.environ[k] for k in FORWARDED_ENV if k in os.environ})
    return {"env_vars": env}


def one_line(exc: BaseException) -> str:
    """`Type: first line of the message` of `exc` (the exception a Ray task raised, where
    Ray wraps it; a PegrlError's own text)."""
    cause = getattr(exc, "cause", None)  # ray.exceptions.RayTaskError wraps the task's own
    if isinstance(cause, BaseException):
        exc = cause
    lines = str(exc).strip().splitlines()
    text = lines[0] if lines else ""
    return text if isinstance(exc, PegrlError) else f"{type(exc).__name__}: {text}".rstrip(": ")


@contextmanager
def ray_session(address: str) -> Iterator[Any]:
    """The `ray` module, initialised for `address` (`local`: a new instance on this
    machine) unless it already is; an instance started here is shut down at the end."""
    try:
        import ray  # an optional extra: imported only when a command asks for Ray
    except ImportError as exc:
        raise PegrlError(f"--ray needs the ray package ({RAY_EXTRA})") from exc
    started = False
    if not ray.is_initialized():
        try:
            ray.init(address=address, include_dashboard=False)
        except Exception as exc:  # no cluster there, a version mismatch, ...
            raise PegrlError(f"--ray {address}: {one_line(exc)}") from None
        started = True
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()


def _call(fn: Callable[[U], R], unit: U) -> R:
    """A Ray task: `fn(unit)` (`fn` arrives once through Ray's object store)."""
    return fn(unit)


class _Here:
    """Units run in this process, one at a time, as they are submitted."""

    def __init__(self, fn: Callable[[Any], Any]) -> None:
        self.fn = fn

    def submit(self, unit: Any) -> cf.Future:
        done: cf.Future = cf.Future()
        try:
            done.set_result(self.fn(unit))
        except Exception as exc:
            done.set_exception(exc)
        return done

    def cancel(self) -> None:
        """Nothing runs once `submit` returns."""


class _Pool:
    """Units on a local executor (spawned processes, or threads)."""

    def __init__(self, fn: Callable[[Any], Any], executor: cf.Executor) -> None:
        self.fn, self.executor = fn, executor

    def submit(self, unit: Any) -> cf.Future:
        return self.executor.submit(self.fn, unit)

    def cancel(self) -> None:
        self.executor.shutdown(wait=False, cancel_futures=True)


class _Ray:
    """One Ray task per unit: `_call(fn, unit)` with this process's `runtime_env`."""

    def __init__(self, fn: Callable[[Any], Any], ray: Any, num_cpus: float) -> None:
        self.ray = ray
        self.fn_ref = ray.put(fn)
        # max_retries=0: a task whose worker died is reported, not run again unseen
        self.remote = ray.remote(_call).options(
            num_cpus=num_cpus, max_retries=0, runtime_env=runtime_env()
        )
        self.refs: list[Any] = []

    def submit(self, unit: Any) -> cf.Future:
        ref = self.remote.remote(self.fn_ref, unit)
        self.refs.append(ref)
        return ref.future()

    def cancel(self) -> None:
        for ref in self.refs:
            self.ray.cancel(ref)  # a KeyboardInterrupt in the task; finished ones ignore it


@contextmanager
def _runner(fn: Callable[[Any], Any], placement: Placement, in_threads: bool) -> Iterator[Any]:
    if placement.ray is not None:
        with ray_session(placement.ray) as ray:
            yield _Ray(fn, ray, placement.num_cpus)
        return
    if placement.jobs == 1 and not in_threads:
        yield _Here(fn)
        return
    if in_threads:
        executor: cf.Executor = cf.ThreadPoolExecutor(placement.jobs)
    else:  # spawn: a fork would copy this process's torch and MuJoCo state
        executor = cf.ProcessPoolExecutor(placement.jobs, multiprocessing.get_context("spawn"))
    with executor:
        yield _Pool(fn, executor)


def dispatch(
    fn: Callable[[U], R],
    units: Sequence[U],
    names: Sequence[str],
    placement: Placement = HERE,
    *,
    desc: str,
    unit: str = "unit",
    on_result: Callable[[int, R], Mapping[str, Any] | None] | None = None,
    in_threads: bool = False,
    initial: int = 0,
    progress: bool | None = None,
) -> list[R]:
    """`[fn(u) for u in units]`, each unit run where `placement` says (module docstring).

    `names[i]` names unit i in errors and on the progress display (`desc`, counting
    `unit`s; `initial`: units done before, counted in the total). `on_result(i, result)`
    runs in this process as each unit ends and may return figures for the display.
    `in_threads`: the units' work is a child process of their own, so local parallel
    units run in threads of this process. `fn` and the units must be picklable for
    local processes and Ray (module-level functions, `functools.partial` of them).
    """
    if len(names) != len(units):
        raise ValueError("dispatch: one name per unit")
    results: dict[int, R] = {}
    window = len(units) if placement.ray is not None else placement.jobs
    queue = list(range(len(units)))
    flight: dict[cf.Future, int] = {}
    total = initial + len(units)
    with Progress(total, desc, unit, initial=initial, enabled=progress) as bar:

        def finish(future: cf.Future, i: int) -> None:
            exc = future.exception()
            if exc is not None:  # the unit's own traceback stays in __cause__ (and Ray's logs)
                raise PegrlError(f"{desc}: {names[i]} failed: {one_line(exc)}") from exc
            results[i] = future.result()
            figures = on_result(i, results[i]) if on_result is not None else None
            bar.update(1, last=names[i], **(figures or {}))

        with _runner(fn, placement, in_threads) as runner:
            try:
                while queue or flight:
                    while queue and len(flight) < window:
                        i = queue.pop(0)
                        flight[runner.submit(units[i])] = i
                    done, _ = cf.wait(list(flight), return_when=cf.FIRST_COMPLETED)
                    for future in done:
                        finish(future, flight.pop(future))
            except KeyboardInterrupt:
                runner.cancel()
                _drain(flight, finish)
                raise
            except PegrlError:
                runner.cancel()
                raise
    return [results[i] for i in range(len(units))]


def _drain(flight: dict[cf.Future, int], finish: Callable[[cf.Future, int], None]) -> None:
    """After Ctrl-C: wait for the units in flight and keep what they finish (a second
    Ctrl-C stops waiting); their errors (the interrupt itself) are not reported, and an
    `on_result` that stops the dispatch (KeyboardInterrupt) does not stop the wait."""
    # a future cancelled before it started never completes (as_completed would wait on it)
    for future in [f for f in flight if f.cancelled()]:
        del flight[future]
    try:
        for future in cf.as_completed(list(flight)):
            i = flight.pop(future)
            try:
                finish(future, i)
            except (PegrlError, cf.CancelledError, KeyboardInterrupt):
                continue
    except KeyboardInterrupt:
        pass
