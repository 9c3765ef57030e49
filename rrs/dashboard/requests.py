"""Reading the dashboard's requests: a JSON object, its fields, the Act settings; and
the guard that turns the project's errors into a 400 with the message for the page."""

from __future__ import annotations

import json
from collections.abc import Awaitable, Callable
from dataclasses import fields
from typing import Any

from starlette.requests import Request
from starlette.responses import JSONResponse, Response

from rrs.core.errors import ConfigError, RainError
from rrs.dashboard.config import ActConfig

Handler = Callable[[Request], Awaitable[Response]]


async def body(request: Request) -> dict[str, Any]:
    try:
        data = await request.json()
    except json.JSONDecodeError as exc:
        raise ConfigError(f"the request body is not JSON: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError("the request body must be a JSON object")
    return data


def field(data: dict[str, Any], key: str, kind: type) -> Any:
    if key not in data:
        raise ConfigError(f"the request lacks {key!r}")
    try:
        return kind(data[key])
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{key}={data[key]!r} is not a {kind.__name__}") from exc


def act_config(data: dict[str, Any]) -> ActConfig:
    known = {f.name: f for f in fields(ActConfig)}
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ConfigError(f"unknown settings {unknown}; the Act page takes {sorted(known)}")
    kinds = {"seed": int, "episode": int, "resolution": int, "fps": float, "torch_threads": int}
    optional = ("checkpoint", "split", "sam2_path")
    values: dict[str, Any] = {k: (None if v in ("", None) and k in optional else
                                  field(data, k, kinds.get(k, str)))
                              for k, v in data.items()}  # fmt: skip
    return ActConfig(**values)


def guarded(fn: Handler) -> Handler:
    async def handler(request: Request) -> Response:
        try:
            return await fn(request)
        except RainError as exc:
            return JSONResponse({"error": str(exc)}, status_code=400)

    return handler
