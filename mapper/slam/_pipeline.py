"""Mapping behind tracking: a frame's map work (densify, the mapping round, pruning) runs on one worker thread while
the caller tracks the next frame.

    worker = MapWorker()
    done = worker.submit(job)    # waits for the previous job first (one in flight), returns its result or None
    worker.wait()                # the map is up to date: before anything reads the Gaussians
    worker.close()

Why a thread: the tracker's kernels (native alignment, the rasterizer) and torch release the GIL, so on two cores a
frame costs about max(tracking, mapping) instead of their sum. Why one job in flight: the map trails tracking by at
most one frame, and the jobs run in submission order on one thread, so the Gaussians go through exactly the states
they go through with the work done inline; the only reader on the caller's side (the splat-loss tracker of a
frame the alignment refused) waits for the worker first. Nothing in the map work draws random numbers, so a run
is the same with the worker as without it (tests/mapper/test_slam_pipeline.py compares them).

An exception in a job is raised by the next `submit` / `wait`.
"""
from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any, Callable


class MapWorker:
    """One background thread that runs map jobs in submission order, at most one at a time."""

    def __init__(self) -> None:
        self._executor: ThreadPoolExecutor | None = ThreadPoolExecutor(max_workers=1,
                                                                       thread_name_prefix="goslam-mapping")
        self._pending: Future | None = None

    def submit(self, job: Callable[[], Any]) -> Any:
        """Wait for the job in flight (returning its result), then start `job`."""
        previous = self.wait()
        if self._executor is None:
            raise RuntimeError("MapWorker is closed")
        self._pending = self._executor.submit(job)
        return previous

    def wait(self) -> Any:
        """The result of the job in flight once it has finished, or None when none was; re-raises its error."""
        pending, self._pending = self._pending, None
        return None if pending is None else pending.result()

    @property
    def busy(self) -> bool:
        return self._pending is not None

    def close(self) -> None:
        """Finish the job in flight (its result and error are dropped) and stop the thread."""
        if self._executor is not None:
            try:
                self.wait()
            except BaseException:   # closing after a failed build: the error was (or will be) reported elsewhere
                pass
            self._executor.shutdown(wait=True)
            self._executor = None
