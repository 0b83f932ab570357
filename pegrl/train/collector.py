"""Collector batches for the training loop, in one thread or two (method §6: the paper's action
and learning threads).

Both `SyncCollector` and `BackgroundCollector` wrap TorchRL's `Collector` as an iterator of
batches, so the loop is the same `for batch in collector:` in either mode:

- `SyncCollector` collects each batch when the loop asks for it, after the loop has learned
  from the previous one: one thread, a fixed order, the same seed gives the same run;
- `BackgroundCollector` collects in its own thread and hands batches over a queue of one:
  while the loop stores and learns from batch k, the thread collects batch k + 1 and then
  waits for the loop to take it. The collector is thus at most one batch ahead of the
  learner, and the update-to-data ratio is the synchronous mode's.

The collector acts with its own copy of the actor. `WeightHandoff` moves the learner's
weights into it (across devices when the learner is on a GPU): the learner `publish`es
after its updates, the collector `take`s the last published weights before each batch, so
neither thread reads parameters while the other writes them. With collector workers
(`pegrl.train.workers`) that copy lives in the main process, and after each `take` its
weights (epsilon included) go to the workers through TorchRL's
`update_policy_weights_`.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Iterator
from types import TracebackType
from typing import Self

from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.collectors import BaseCollector

from pegrl.train.workers import worker_weights

__all__ = ["BackgroundCollector", "SyncCollector", "WeightHandoff"]

_POLL_S = 0.05
"""How often a waiting thread looks at the stop flags (seconds)."""


class WeightHandoff:
    """The learner actor's weights on their way to the collector's copy of the actor."""

    def __init__(self, learner: TensorDictModuleBase, collector: TensorDictModuleBase) -> None:
        self._learner = TensorDict.from_module(learner).data
        self._published = self._learner.clone()
        self._collector = TensorDict.from_module(collector).data
        self._lock = threading.Lock()

    def publish(self) -> None:
        """Learner side: copy the actor's current weights for the collector."""
        with self._lock:
            self._published.copy_(self._learner)

    def take(self) -> None:
        """Collector side: copy the last published weights into the collector's actor."""
        with self._lock:
            self._collector.copy_(self._published)


class SyncCollector:
    """`collector`'s batches, each collected when asked for, with the weights published up
    to then; ends when the collector has its frames or `stop` is set.

    `workers_policy`: for a collector whose workers hold their own policies
    (`pegrl.train.workers`), the main process's exploration policy, whose weights are
    sent to them before each batch; None: `collector` acts with the policy in this
    process, which `WeightHandoff.take` updates in place."""

    def __init__(
        self,
        collector: BaseCollector,
        weights: WeightHandoff,
        stop: threading.Event,
        workers_policy: TensorDictModuleBase | None = None,
    ):
        self.collector = collector
        self.weights = weights
        self.stop = stop
        self._workers_weights = None if workers_policy is None else worker_weights(workers_policy)
        self.last_seconds = 0.0
        """Seconds the last batch took to collect."""

    def _next(self, batches: Iterator[TensorDictBase]) -> tuple[TensorDictBase, float] | None:
        """Take the published weights (and send them to the workers), then collect the next
        batch: (batch, seconds), or None once the collector has its frames."""
        self.weights.take()
        if self._workers_weights is not None:
            self.collector.update_policy_weights_(self._workers_weights)
        t0 = time.perf_counter()
        try:
            batch = next(batches)
        except StopIteration:
            return None
        return batch, time.perf_counter() - t0

    def __iter__(self) -> Iterator[TensorDictBase]:
        batches = iter(self.collector)
        while not self.stop.is_set():
            item = self._next(batches)
            if item is None:
                return
            batch, self.last_seconds = item
            yield batch

    def shutdown(self) -> None:
        self.collector.shutdown()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.shutdown()


class _End:
    """The thread's last item: the collector ran out of frames, or `error` stopped it."""

    def __init__(self, error: BaseException | None = None) -> None:
        self.error = error


class BackgroundCollector(SyncCollector):
    """`collector`'s batches, collected in a background thread one batch ahead of the loop.

    The thread takes the published weights, collects a batch, puts it on a queue of size one
    and waits until the loop takes it before it starts the next. `stop` (Ctrl-C) ends the
    iteration at the next batch; an error in the thread is raised in the loop's thread;
    `shutdown` (also on leaving a `with` block, e.g. on a second Ctrl-C) stops the thread
    and joins it, then shuts the collector down. A batch the thread holds when the loop
    stops is dropped (it was never stored, so the counters do not include it).
    """

    def __init__(
        self,
        collector: BaseCollector,
        weights: WeightHandoff,
        stop: threading.Event,
        workers_policy: TensorDictModuleBase | None = None,
    ):
        super().__init__(collector, weights, stop, workers_policy)
        self._queue: queue.Queue[tuple[TensorDictBase, float] | _End] = queue.Queue(maxsize=1)
        self._may_collect = threading.Semaphore(1)
        self._halt = threading.Event()
        self._thread = threading.Thread(target=self._collect, name="pegrl-collector")
        self._thread.start()

    def _halted(self) -> bool:
        return self._halt.is_set() or self.stop.is_set()

    def _put(self, item: tuple[TensorDictBase, float] | _End) -> None:
        while not self._halted():
            try:
                self._queue.put(item, timeout=_POLL_S)
                return
            except queue.Full:
                continue

    def _collect(self) -> None:
        """The action thread."""
        end = _End()
        try:
            batches = iter(self.collector)
            while not self._halted():
                if not self._may_collect.acquire(timeout=_POLL_S) or self._halted():
                    continue
                item = self._next(batches)
                if item is None:
                    break
                self._put(item)
        except BaseException as exc:  # re-raised in the loop's thread
            end = _End(exc)
        self._put(end)

    def __iter__(self) -> Iterator[TensorDictBase]:
        while not self.stop.is_set():
            try:
                item = self._queue.get(timeout=_POLL_S)
            except queue.Empty:
                if not self._thread.is_alive() and self._queue.empty():
                    return  # the thread saw `stop` first and put nothing more
                continue
            if isinstance(item, _End):
                if item.error is not None:
                    raise item.error
                return
            batch, self.last_seconds = item
            self._may_collect.release()  # the thread collects the next batch meanwhile
            yield batch

    def shutdown(self) -> None:
        self._halt.set()
        self._thread.join()
        super().shutdown()
