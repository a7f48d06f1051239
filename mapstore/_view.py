"""`mapstore view`: a live Foxglove WebSocket server of a map (the messages of `_foxglove`).

A map does not change, but a WebSocket subscriber only receives what is logged after it subscribes. So every
topic keeps its latest message ("latched"), and a subscription makes the publisher thread log that topic's
message again; the keyframes play in a loop (camera pose, image, calibration) so the camera moves along the
trajectory. Live messages are stamped with the wall clock: Foxglove's live view shows the newest data.
"""
from __future__ import annotations

import queue
import threading
import time
from dataclasses import dataclass

from schemas import UserInputError

from . import _foxglove as fx
from ._errors import MapInputError, MapstoreError


class ViewServerError(MapstoreError, UserInputError):
    """The WebSocket server could not start (port taken, bad host)."""


    def __init__(self, host: str, port: int, cause: str) -> None:
        super().__init__(f"cannot serve Foxglove WebSocket on {host}:{port}: {cause}")


@dataclass(frozen=True)
class ViewOptions:
    """host/port: where the WebSocket listens (port 0: any free port); keyframe_period_s: seconds per keyframe of
    the loop (0: only the first keyframe); max_splats: thin the cloud to at most this many points."""

    host: str = "127.0.0.1"
    port: int = 8765
    keyframe_period_s: float = 1.0
    max_splats: int | None = None
    name: str = "goslam"


def _listener(wanted: "queue.SimpleQueue[str]"):
    """A foxglove ServerListener that hands each new subscription's topic to the publisher thread (it never logs
    itself: the callback runs on the server's thread)."""
    from foxglove.websocket import ServerListener

    class Listener(ServerListener):
        def on_subscribe(self, client, channel) -> None:
            wanted.put(channel.topic)

    return Listener()


class FoxgloveView:
    """A latched Foxglove WebSocket publisher. `publish(topic, message)` sends a message and keeps it as the topic's
    latest, re-sent to every later subscriber. Use as a context manager, or start() / stop()."""

    def __init__(self, *, options: ViewOptions = ViewOptions()) -> None:
        if not 0 <= int(options.port) <= 65535:
            raise MapInputError(f"--port must be 0..65535, got {options.port}")
        if options.keyframe_period_s < 0:
            raise MapInputError(f"keyframe period must be >= 0 s, got {options.keyframe_period_s}")
        fx._fox()
        import foxglove

        self.options = options
        self._context = foxglove.Context()
        self._channels: dict[str, object] = {}
        self._latest: dict[str, object] = {}
        self._lock = threading.Lock()
        self._wanted: queue.SimpleQueue[str] = queue.SimpleQueue()
        self._stop = threading.Event()
        self._server = None
        self._thread: threading.Thread | None = None
        self._tick = None   # called by the publisher thread every keyframe period

    @property
    def port(self) -> int:
        if self._server is None:
            raise MapstoreError("the Foxglove view is not started")
        return int(self._server.port)

    @property
    def url(self) -> str:
        return f"ws://{self.options.host}:{self.port}"

    def start(self) -> "FoxgloveView":
        import foxglove

        try:
            self._server = foxglove.start_server(name=self.options.name, host=self.options.host,
                                                 port=int(self.options.port), context=self._context,
                                                 server_listener=_listener(self._wanted))
        except Exception as e:  # the SDK raises RuntimeError with the OS reason (address in use, ...)
            raise ViewServerError(self.options.host, self.options.port, str(e).splitlines()[0]) from None
        self._thread = threading.Thread(target=self._run, name="goslam-foxglove", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._wanted.put("")
        if self._thread is not None:
            self._thread.join(timeout=10)
        if self._server is not None:
            self._server.stop()

    def __enter__(self) -> "FoxgloveView":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def publish(self, topic: str, message) -> None:
        """Log `message` on `topic` now and keep it as the topic's latest (the channel is made on first use)."""
        with self._lock:
            ch = self._channels.get(topic)
            if ch is None:
                ch = self._channels[topic] = fx.channel_for(message, topic, context=self._context)
            self._latest[topic] = message
        ch.log(message, log_time=time.time_ns())

    def _run(self) -> None:
        period = self.options.keyframe_period_s
        next_tick = time.monotonic()
        while not self._stop.is_set():
            timeout = max(0.0, next_tick - time.monotonic()) if (self._tick and period > 0) else None
            try:
                topic = self._wanted.get(timeout=timeout)
            except queue.Empty:
                topic = None
            if self._stop.is_set():
                return
            if topic:
                with self._lock:
                    ch, msg = self._channels.get(topic), self._latest.get(topic)
                if ch is not None and msg is not None:
                    ch.log(msg, log_time=time.time_ns())
            if self._tick is not None and period > 0 and time.monotonic() >= next_tick:
                self._tick()
                next_tick = max(next_tick + period, time.monotonic())


class MapView(FoxgloveView):
    """`mapstore view`: a map's splats, objects, trajectory and frustums latched, keyframes in a loop."""

    def __init__(self, m, *, options: ViewOptions = ViewOptions()) -> None:
        super().__init__(options=options)
        self.map = m
        self._k = 0

    def start(self) -> "MapView":
        super().start()
        now = time.time_ns()
        for topic, msg in fx.static_messages(self.map, stamp_ns=now, max_splats=self.options.max_splats):
            self.publish(topic, msg)
        if self.map.keyframes:
            self._show_keyframe()
            if self.options.keyframe_period_s > 0 and len(self.map.keyframes) > 1:
                self._tick = self._show_keyframe
                self._wanted.put("")   # wake the publisher thread: it now has a loop to run
        return self

    def _show_keyframe(self) -> None:
        kfs = self.map.keyframes
        for topic, msg in fx.keyframe_messages(self.map, kfs[self._k % len(kfs)].id, stamp_ns=time.time_ns()):
            self.publish(topic, msg)
        self._k += 1
