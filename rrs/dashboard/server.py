"""Serving the dashboard with uvicorn: in the foreground (``rrs dashboard``) or in a thread
(the browser tests and the benchmark)."""

from __future__ import annotations

import socket
import threading
import time
from typing import Any

from rrs.core._optional import require
from rrs.core.errors import RainError
from rrs.dashboard.app import create_app
from rrs.dashboard.config import DashboardConfig


def _server(config: DashboardConfig, port: int) -> Any:
    uvicorn = require("uvicorn")
    app = create_app(config)
    cfg = uvicorn.Config(app, host=config.host, port=port, log_level="warning",
                         ws="websockets-sansio", timeout_graceful_shutdown=3)
    return uvicorn.Server(cfg), app


def serve(config: DashboardConfig) -> None:
    """Serve until Ctrl-C; prints the address."""
    server, _ = _server(config, config.port)
    print(f"rrs dashboard: http://{config.host}:{config.port}/act  and  /label  (Ctrl-C stops)",
          flush=True)  # fmt: skip
    server.run()


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port nobody listens on now."""
    with socket.socket() as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


class BackgroundServer:
    """The dashboard in a thread of this process; ``url`` once :meth:`start` returned."""

    def __init__(self, config: DashboardConfig) -> None:
        port = config.port or free_port(config.host)
        self.server, self.app = _server(config, port)
        self.url = f"http://{config.host}:{port}"
        self._thread = threading.Thread(target=self.server.run, name="rrs-dashboard",
                                        daemon=True)  # fmt: skip

    def start(self, timeout: float = 30.0) -> BackgroundServer:
        self._thread.start()
        end = time.monotonic() + timeout
        while not self.server.started:
            if time.monotonic() > end or not self._thread.is_alive():
                raise RainError(f"the dashboard did not start on {self.url}")
            time.sleep(0.05)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        self._thread.join(timeout=30)

    def __enter__(self) -> BackgroundServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
