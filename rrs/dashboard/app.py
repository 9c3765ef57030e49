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
from collections.abc import AsyncIterator, Awaitable, Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, RedirectResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from rrs.core.errors import ConfigError, RainError
from rrs.dashboard.act import ActSession
from rrs.dashboard.config import ActConfig, DashboardConfig
from rrs.dashboard.label import LabelSession

STATIC = Path(__file__).resolve().parent / "static"
Handler = Callable[[Request], Awaitable[Response]]


async def _body(request: Request) -> dict[str, Any]:
    try:
        data = await request.json()
    except json.JSONDecodeError as exc:
        raise ConfigError(f"the request body is not JSON: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError("the request body must be a JSON object")
    return data


def _field(data: dict[str, Any], key: str, kind: type) -> Any:
    if key not in data:
        raise ConfigError(f"the request lacks {key!r}")
    try:
        return kind(data[key])
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{key}={data[key]!r} is not a {kind.__name__}") from exc


def _act_config(data: dict[str, Any]) -> ActConfig:
    known = {f.name: f for f in fields(ActConfig)}
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ConfigError(f"unknown settings {unknown}; the Act page takes {sorted(known)}")
    kinds = {"seed": int, "episode": int, "resolution": int, "fps": float, "torch_threads": int}
    optional = ("checkpoint", "split", "sam2_path")
    values: dict[str, Any] = {k: (None if v in ("", None) and k in optional else
                                  _field(data, k, kinds.get(k, str)))
                              for k, v in data.items()}  # fmt: skip
    return ActConfig(**values)


def _guarded(fn: Handler) -> Handler:
    async def handler(request: Request) -> Response:
        try:
            return await fn(request)
        except RainError as exc:
            return JSONResponse({"error": str(exc)}, status_code=400)

    return handler


def create_app(config: DashboardConfig) -> Starlette:
    """The application; its sessions are ``app.state.act`` and ``app.state.label``."""
    act = ActSession(config.act)
    label = LabelSession()
    if config.dataset:
        label.open(config.dataset, config.registry)

    async def act_state(request: Request) -> Response:
        return JSONResponse(act.state())

    async def act_open(request: Request) -> Response:
        cfg = _act_config(await _body(request))
        return JSONResponse(await run_in_threadpool(act.open, cfg))

    async def act_command(request: Request) -> Response:
        name = _field(await _body(request), "name", str)
        return JSONResponse(await run_in_threadpool(act.command, name))

    async def act_click(request: Request) -> Response:
        d = await _body(request)
        view, x, y = _field(d, "view", str), _field(d, "x", int), _field(d, "y", int)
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

    async def label_open(request: Request) -> Response:
        d = await _body(request)
        path, reg = _field(d, "path", str), str(d.get("registry") or config.registry)
        return JSONResponse(await run_in_threadpool(label.open, path, reg))

    async def label_info(request: Request) -> Response:
        return JSONResponse(label.info())

    async def label_frame(request: Request) -> Response:
        q = dict(request.query_params)
        args = _field(q, "episode", int), _field(q, "view", str), _field(q, "frame", int)
        data = await run_in_threadpool(label.frame_jpeg, *args)
        return Response(data, media_type="image/jpeg")

    async def label_boxes(request: Request) -> Response:
        rows = (await _body(request)).get("boxes")
        return JSONResponse({"boxes": label.set_boxes(rows)})

    async def label_save(request: Request) -> Response:
        out = _field(await _body(request), "out", str)
        return JSONResponse(await run_in_threadpool(label.save, out))

    async def label_track(request: Request) -> Response:
        d = await _body(request)
        ep, view = _field(d, "episode", int), _field(d, "view", str)
        return JSONResponse(await run_in_threadpool(label.track, ep, view))

    async def label_timeline(request: Request) -> Response:
        ep = _field(dict(request.query_params), "episode", int)
        return JSONResponse({"subtasks": label.timeline(ep)})

    def page(name: str) -> Handler:
        async def serve(request: Request) -> Response:
            return FileResponse(STATIC / name)

        return serve

    async def home(request: Request) -> Response:
        return RedirectResponse("/act")

    api = [("/api/act/state", act_state, "GET"), ("/api/act/open", act_open, "POST"),
           ("/api/act/command", act_command, "POST"), ("/api/act/click", act_click, "POST"),
           ("/api/label/open", label_open, "POST"), ("/api/label/info", label_info, "GET"),
           ("/api/label/frame", label_frame, "GET"), ("/api/label/boxes", label_boxes, "POST"),
           ("/api/label/save", label_save, "POST"), ("/api/label/track", label_track, "POST"),
           ("/api/label/timeline", label_timeline, "GET")]  # fmt: skip
    routes = [Route("/", home), Route("/act", page("act.html")),
              Route("/label", page("label.html")),
              *[Route(p, _guarded(h), methods=[m]) for p, h, m in api],
              WebSocketRoute("/ws/act", stream),
              Mount("/static", StaticFiles(directory=STATIC), name="static")]  # fmt: skip
    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        yield
        await run_in_threadpool(act.close)

    app = Starlette(routes=routes, lifespan=lifespan)
    app.state.act, app.state.label = act, label
    return app
