"""The dashboard's routes (Starlette): the two pages, their JSON API and the Act stream.

=====================  ==================================================================
``GET /act``, ``/label``  the pages (static HTML/JS/CSS of ``rrs/dashboard/static``)
``/api/act/...``       ``state`` (GET); ``open``, ``command``, ``click`` (POST, JSON)
``/ws/act``            the stream: a JSON text message (the state), then one binary message
                       per camera (a byte: the camera's index, then the JPEG), per frame
``/api/label/...``     ``open``, ``boxes``, ``save``, ``track`` (POST); ``info``,
                       ``timeline`` (GET); ``frame`` (GET, a JPEG)
=====================  ==================================================================

A handler that meets the project's error (:class:`rrs.core.errors.RainError`: an unknown
checkpoint, a folder that is not a dataset, a click on the background) answers 400 with
``{"error": message}``, which the page shows; the server keeps running.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
from collections.abc import AsyncIterator
from pathlib import Path

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, RedirectResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from rrs.dashboard.act import ActSession
from rrs.dashboard.config import DashboardConfig
from rrs.dashboard.label import LabelSession
from rrs.dashboard.label_routes import label_api
from rrs.dashboard.requests import Handler, act_config, body, field, guarded

STATIC = Path(__file__).resolve().parent / "static"


def create_app(config: DashboardConfig) -> Starlette:
    """The application; its sessions are ``app.state.act`` and ``app.state.label``."""
    act = ActSession(config.act)
    label = LabelSession()
    if config.dataset:
        label.open(config.dataset, config.registry)

    async def act_state(request: Request) -> Response:
        return JSONResponse(act.state())

    async def act_open(request: Request) -> Response:
        cfg = act_config(await body(request))
        return JSONResponse(await run_in_threadpool(act.open, cfg))

    async def act_command(request: Request) -> Response:
        name = field(await body(request), "name", str)
        return JSONResponse(await run_in_threadpool(act.command, name))

    async def act_click(request: Request) -> Response:
        d = await body(request)
        view, x, y = field(d, "view", str), field(d, "x", int), field(d, "y", int)
        return JSONResponse(await run_in_threadpool(act.click, view, x, y))

    async def stream(ws: WebSocket) -> None:
        await ws.accept()
        seq = -1
        closed = asyncio.Event()

        async def listen() -> None:  # the page sends nothing: this only sees it leave
            with contextlib.suppress(WebSocketDisconnect):
                while (await ws.receive())["type"] != "websocket.disconnect":
                    pass
            closed.set()

        listener = asyncio.create_task(listen())
        try:
            while not closed.is_set():
                now, frames = act.frames()
                if now != seq:
                    seq = now
                    state = act.state()
                    await ws.send_text(json.dumps(state))
                    for i, cam in enumerate(state.get("cameras", [])):
                        if cam in frames:
                            await ws.send_bytes(bytes([i]) + frames[cam])
                await asyncio.sleep(0.01)
        except WebSocketDisconnect:
            return
        finally:
            listener.cancel()

    def page(name: str) -> Handler:
        async def serve(request: Request) -> Response:
            return FileResponse(STATIC / name)

        return serve

    async def home(request: Request) -> Response:
        return RedirectResponse("/act")

    api = [("/api/act/state", act_state, "GET"), ("/api/act/open", act_open, "POST"),
           ("/api/act/command", act_command, "POST"), ("/api/act/click", act_click, "POST"),
           *label_api(label, config.registry)]  # fmt: skip
    routes = [Route("/", home), Route("/act", page("act.html")),
              Route("/label", page("label.html")),
              *[Route(p, guarded(h), methods=[m]) for p, h, m in api],
              WebSocketRoute("/ws/act", stream),
              Mount("/static", StaticFiles(directory=STATIC), name="static")]  # fmt: skip
    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        yield
        await run_in_threadpool(act.close)

    app = Starlette(routes=routes, lifespan=lifespan)
    app.state.act, app.state.label = act, label
    return app
