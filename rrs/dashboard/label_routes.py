"""The Label page's JSON API over a :class:`~rrs.dashboard.label.LabelSession`."""

from __future__ import annotations

from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import JSONResponse, Response

from rrs.dashboard.label import LabelSession
from rrs.dashboard.requests import Handler, body, field


def label_api(label: LabelSession, registry: str) -> list[tuple[str, Handler, str]]:
    """(path, handler, method) of every Label route; ``registry`` is the default one."""

    async def label_open(request: Request) -> Response:
        d = await body(request)
        path, reg = field(d, "path", str), str(d.get("registry") or registry)
        return JSONResponse(await run_in_threadpool(label.open, path, reg))

    async def label_info(request: Request) -> Response:
        return JSONResponse(label.info())

    async def label_frame(request: Request) -> Response:
        q = dict(request.query_params)
        args = field(q, "episode", int), field(q, "view", str), field(q, "frame", int)
        data = await run_in_threadpool(label.frame_jpeg, *args)
        return Response(data, media_type="image/jpeg")

    async def label_boxes(request: Request) -> Response:
        rows = (await body(request)).get("boxes")
        return JSONResponse({"boxes": label.set_boxes(rows)})

    async def label_save(request: Request) -> Response:
        out = field(await body(request), "out", str)
        return JSONResponse(await run_in_threadpool(label.save, out))

    async def label_track(request: Request) -> Response:
        d = await body(request)
        ep, view = field(d, "episode", int), field(d, "view", str)
        return JSONResponse(await run_in_threadpool(label.track, ep, view))

    async def label_timeline(request: Request) -> Response:
        ep = field(dict(request.query_params), "episode", int)
        return JSONResponse({"subtasks": label.timeline(ep)})

    return [("/api/label/open", label_open, "POST"), ("/api/label/info", label_info, "GET"),
            ("/api/label/frame", label_frame, "GET"), ("/api/label/boxes", label_boxes, "POST"),
            ("/api/label/save", label_save, "POST"), ("/api/label/track", label_track, "POST"),
            ("/api/label/timeline", label_timeline, "GET")]  # fmt: skip
