"""The Act page's session: one worker thread owns the robot and runs the loop.

The simulator's GL contexts belong to the thread that made them, and a real robot wants
one caller too, so every action on the :class:`~rrs.dashboard.live.Live` loop (open,
tick, buttons, clicks) runs in the session's worker thread; the HTTP handlers submit
them and wait (:meth:`ActSession.call`). While running, the worker ticks the live runner
at up to ``fps`` Hz and, after every tick, renders each camera with its target mask and
the plan (:mod:`rrs.dashboard.overlay`) for the stream. Bad input (an unknown checkpoint,
a click on the background) raises the project's errors, which the handlers show on the
page; a failure inside a tick pauses the loop with its message.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

import numpy as np

from examples.robot_env import IMAGE_PREFIX
from examples.scene import INSTANCE_IDS
from rrs.core.errors import ConfigError, RainError
from rrs.dashboard.config import ActConfig
from rrs.dashboard.live import Live, open_live
from rrs.dashboard.overlay import compose, jpeg
from rrs.dashboard.state import act_state

log = logging.getLogger(__name__)
COMMANDS = ("start", "pause", "stop", "next", "previous", "reset")
_NAMES = {v: k for k, v in INSTANCE_IDS.items()}


class ActSession:
    """The Act loop behind the page (see the module docstring)."""

    def __init__(self, config: ActConfig | None = None) -> None:
        self.live: Live | None = None
        self.running = False
        self.message, self.error = "", False
        self.clicked: dict[int, str] = {}  # subtask index -> what the click picked
        self.tick_ms: deque[float] = deque(maxlen=50)
        self.query_ms: deque[float] = deque(maxlen=20)
        self._jobs: queue.Queue[tuple[Callable[[], Any], Future[Any]]] = queue.Queue()
        self._lock = threading.Lock()
        self._frames: dict[str, bytes] = {}
        self._seq = 0
        self._state: dict[str, Any] = act_state(self)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._work, name="rrs-act", daemon=True)
        self._thread.start()
        if config is not None:  # nobody waits for it: a failure is logged and shown
            self.submit(lambda: self._open(config)).add_done_callback(self._log_failure)

    # -- called from any thread ---------------------------------------------------------
    def submit(self, fn: Callable[[], Any]) -> Future[Any]:
        """Run ``fn`` in the worker thread; its future."""
        fut: Future[Any] = Future()
        self._jobs.put((fn, fut))
        return fut

    def call(self, fn: Callable[[], Any], timeout: float = 120.0) -> Any:
        """Run ``fn`` in the worker thread and wait for its result (or its error)."""
        return self.submit(fn).result(timeout)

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
        """Stop the worker and disconnect the robot."""
        self.submit(self._close)
        self._stop.set()
        self._thread.join(timeout=30)

    # -- the worker thread --------------------------------------------------------------
    def _work(self) -> None:
        due = time.monotonic()
        while not self._stop.is_set():
            wait = max(0.0, due - time.monotonic()) if self.running else 0.1
            try:
                fn, fut = self._jobs.get(timeout=wait)
            except queue.Empty:
                pass
            else:
                try:
                    result = fn()
                except BaseException as exc:  # handed to the caller, who reports it
                    self._publish()
                    fut.set_exception(exc)
                else:
                    self._publish()  # before the caller reads the state
                    fut.set_result(result)
                continue
            if self.running and self.live is not None and time.monotonic() >= due:
                due = max(due + 1.0 / self.live.config.fps, time.monotonic() - 0.5)
                self._tick()
                self._publish()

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
        if view not in live.robot.cameras:
            raise ConfigError(f"camera {view!r}: the robot's cameras are "
                              f"{list(live.robot.cameras)}")  # fmt: skip
        index = live.runner.current_subtask
        if live.runner.done:
            raise ConfigError("every subtask is done: press reset or previous, then click")
        if not live.env.raw or live.env.stale:
            live.env.observe()
        try:
            follower = live.follow(view, (x, y))
        except RainError as exc:
            self._note(str(exc), error=True)
            raise
        ids = live.robot.instances(view)[follower.mask]
        name = _NAMES.get(int(np.bincount(ids).argmax()), "?") if ids.size else "?"

        def masks(obs: Any) -> dict[str, np.ndarray]:
            return {view: follower.update(obs[IMAGE_PREFIX + view]).astype(np.float32)}

        live.runner.retarget(index, masks)
        live.runner.last_masks = masks(live.env.observe())
        self.clicked[index] = name
        self._note(f"subtask {index} ({live.registry[index].action_type}) now targets the "
                   f"clicked object ({int(follower.mask.sum())} px in {view}; the simulator "
                   f"calls it {name})")  # fmt: skip
        return {"ok": True, "object": name, "pixels": int(follower.mask.sum())}

    def _close(self) -> None:
        self.running = False
        if self.live is not None:
            self.live.close()
            self.live = None
