"""The dashboard's HTTP API: bad input answered with a message, the server still serving;
the pages use only their own files (no network)."""

from __future__ import annotations

import re
from pathlib import Path

import httpx
import pytest

from rrs.dashboard.app import STATIC

pytestmark = pytest.mark.slow  # a server in a thread


@pytest.fixture(scope="module")
def client(server):
    with httpx.Client(base_url=server.url, timeout=60) as c:
        yield c


@pytest.mark.parametrize(("path", "body", "says"), [
    ("/api/act/open", {"checkpoint": "/no/such/run"}, "checkpoint /no/such/run: no such directory"),
    ("/api/act/open", {"policy": "rain"}, "--policy rain needs a checkpoint"),
    ("/api/act/open", {"robot": "ur5"}, "robot='ur5' is not valid"),
    ("/api/act/open", {"wheels": 4}, "unknown settings ['wheels']"),
    ("/api/act/open", {"seed": "many"}, "seed='many' is not a int"),
    ("/api/act/open", {"click_masks": "sam2"}, "--click-masks sam2 needs --sam2-path"),
    ("/api/act/open", {"policy": "mask-servo", "click_masks": "sam2", "sam2_path": "/no/sam"},
     "--sam2-path /no/sam: no config.json"),
    ("/api/act/command", {"name": "start"}, "nothing is open"),
    ("/api/act/click", {"view": "agentview", "x": 3}, "the request lacks 'y'"),
    ("/api/label/open", {"path": "/"}, "/ is not a LeRobot dataset"),
    ("/api/label/save", {"out": "/tmp/x"}, "no dataset is open"),
])  # fmt: skip
def test_bad_input_is_a_400_with_a_message_and_the_server_goes_on(client, path, body, says):
    r = client.post(path, json=body)
    assert r.status_code == 400 and says in r.json()["error"]
    assert client.get("/api/act/state").status_code == 200


def test_a_body_that_is_not_json_is_refused(client) -> None:
    r = client.post("/api/act/command", content=b"start", headers={"Content-Type": "text/plain"})
    assert r.status_code == 400 and "not JSON" in r.json()["error"]


def test_pages_and_their_files_are_served_and_name_nothing_outside(client) -> None:
    assert client.get("/").headers.get("location", "/act").endswith("/act")
    for page in ("/act", "/label"):
        html = client.get(page).text
        for ref in re.findall(r'(?:src|href)="([^"]+)"', html):
            assert ref.startswith("/"), (page, ref)
            assert client.get(ref).status_code == 200, ref
    for f in Path(STATIC).iterdir():
        assert not re.search(r"https?://", f.read_text()), f  # no CDN, no network
