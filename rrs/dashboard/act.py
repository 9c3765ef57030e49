"""The Act page's session: one worker thread owns the robot and runs the loop.

Every action on the :class:`~rrs.dashboard.live.Live` loop (open, tick, buttons, clicks)
runs in the session's :class:`~rrs.dashboard.worker.Worker` thread, which owns the robot;
the HTTP handlers hand them over and wait (:meth:`ActSession.call`). While running, the
worker ticks the live runner at up to ``fps`` Hz and, after every tick, renders each
camera with its target mask and the plan (:mod:`rrs.dashboard.overlay`) for the stream.
Bad input (an unknown checkpoint, a click on the background) raises the project's errors,
which the handlers show on the page; a failure inside a tick pauses the loop with its
message.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

from rrs.core.errors import ConfigError, RainError
from rrs.dashboard.clicks import click_to_act
from rrs.dashboard.config import ActConfig
from rrs.dashboard.live import Live, open_live
from rrs.dashboard.overlay import compose, jpeg
from rrs.dashboard.state import act_state
from rrs.dashboard.worker import Worker

log = logging.getLogger(__name__)
COMMANDS = ("start", "pause", "stop", "next", "previous", "reset")


class ActSession:
    """The Act loop behind the page (see the module docstring)."""

    def __init__(self, config: ActConfig | None = None) -> None:
        self.live: Live | None = None
        self.running = False
        self.message, self.error = "", False
        self.clicked: dict[int, str] = {}  # subtask index -> what the click picked
        self.tick_ms: deque[float] = deque(maxlen=50)
        self.query_ms: deque[float] = deque(maxlen=20)
        self._lock = threading.Lock()
        self._frames: dict[str, bytes] = {}
        self._seq = 0
        self._state: dict[str, Any] = act_state(self)
        self.worker = Worker(step=self._tick, period=self._period, after=self._publish,
                             name="rrs-act")  # fmt: skip
        if config is not None:  # nobody waits for it: a failure is logged and shown
            self.submit(lambda: self._open(config)).add_done_callback(self._log_failure)

    # -- called from any thread ---------------------------------------------------------
    def submit(self, fn: Callable[[], Any]) -> Future[Any]:
        """Run ``fn`` in the worker thread; its future."""
        return self.worker.submit(fn)

    def call(self, fn: Callable[[], Any], timeout: float = 120.0) -> Any:
        """Run ``fn`` in the worker thread and wait for its result (or its error)."""
        return self.worker.call(fn, timeout)

    def open(self, config: ActConfig) -> dict[str, Any]:
        return self.call(lambda: self._open(config))

    def command(self, name: str) -> dict[str, Any]:
        if name not in COMMANDS:
            raise ConfigError(f"command {name!r} is not one of {list(COMMANDS)}")
        return self.call(lambda: self._command(name))

    def click(self, view: str, x: int, y: int) -> dict[str, Any]:
        return self.call(lambda: self._click(view, x, y))

    def state(self) -> dict[str, Any]:
        with self._lock:
            return dict(self._state)

    def frames(self) -> tuple[int, dict[str, bytes]]:
        """The sequence number of the latest frames, and one JPEG per camera."""
        with self._lock:
            return self._seq, dict(self._frames)

    def close(self) -> None:
        """Disconnect the robot and end the worker thread."""
        self.worker.close(self._close)

    # -- in the worker thread -----------------------------------------------------------
    def _period(self) -> float | None:
        """Seconds between ticks while running, else ``None``."""
        return 1.0 / self.live.config.fps if self.running and self.live is not None else None

    def _tick(self) -> None:
        live = self.live
        if live is None:
            return
        t0 = time.perf_counter()
        try:
            tick = live.runner.tick(live.env)
        except RainError as exc:
            self.running = False
            self._note(f"paused: {exc}", error=True)
            return
        except Exception as exc:  # reported on the page and logged with its traceback
            log.exception("the Act loop failed")
            self.running = False
            self._note(f"internal error in the loop: {type(exc).__name__}: {exc}", error=True)
            return
        ms = 1e3 * (time.perf_counter() - t0)
        (self.query_ms if tick.queried else self.tick_ms).append(ms)
        if live.runner.done:
            self.running = False
            self._note("every subtask is done: reset to run again")

    def _log_failure(self, fut: Future[Any]) -> None:
        exc = fut.exception()
        if exc is not None and not isinstance(exc, RainError):
            log.error("opening the Act loop failed", exc_info=exc)
            self._note(f"internal error: {type(exc).__name__}: {exc}", error=True)
            self._publish_state()

    def _publish_state(self) -> None:
        state = act_state(self)
        with self._lock:
            self._state = state

    def _note(self, text: str, *, error: bool = False) -> None:
        self.message, self.error = text, error

    def _publish(self) -> None:
        """Render the cameras (a fresh observation if the last one predates a step)."""
        live = self.live
        frames: dict[str, bytes] = {}
        if live is not None:
            if live.env.stale:
                live.env.observe()
            out = live.runner.last_output
            for cam in live.robot.cameras:
                mask = live.runner.last_masks.get(cam)
                img = compose(live.env.raw[cam], mask, None if out is None else out.plan,
                              live.calibration.get(cam))  # fmt: skip
                frames[cam] = jpeg(img)
        state = act_state(self)
        with self._lock:
            self._frames, self._state = frames, state
            self._seq += 1

    def _open(self, config: ActConfig) -> dict[str, Any]:
        self.running = False
        old, self.live = self.live, None
        if old is not None:
            old.close()
        self.clicked = {}
        self.tick_ms.clear()
        self.query_ms.clear()
        try:
            self.live = open_live(config)
        except RainError as exc:
            self._note(str(exc), error=True)
            raise
        self.live.env.observe()
        self._note(f"opened: {self.live.instruction}")
        return {"ok": True}

    def _need(self) -> Live:
        if self.live is None:
            raise ConfigError("nothing is open: open a checkpoint and a robot first")
        return self.live

    def _command(self, name: str) -> dict[str, Any]:
        live = self._need()
        if name == "start":
            if live.runner.done:
                raise ConfigError("every subtask is done: press reset (or previous) first")
            self.running = True
        elif name == "pause":
            self.running = False
        elif name == "stop":
            self.running = False
            live.runner.reset()
        elif name == "next":
            live.runner.next_subtask()
        elif name == "previous":
            live.runner.previous_subtask()
        elif name == "reset":
            self.running = False
            live.reset()
            self.clicked = {}
            live.env.observe()
        self._note(f"{name}: subtask {live.runner.current_subtask}")
        return {"ok": True}

    def _click(self, view: str, x: int, y: int) -> dict[str, Any]:
        live = self._need()
        try:
            got = click_to_act(live, view, x, y)
        except RainError as exc:
            self._note(str(exc), error=True)
            raise
        self.clicked[got.subtask] = got.name
        self._note(f"subtask {got.subtask} ({live.registry[got.subtask].action_type}) now "
                   f"targets the clicked object ({got.pixels} px in {view}; the simulator "
                   f"calls it {got.name})")  # fmt: skip
        return {"ok": True, "object": got.name, "pixels": got.pixels}

    def _close(self) -> None:
        self.running = False
        if self.live is not None:
            self.live.close()
            self.live = None
