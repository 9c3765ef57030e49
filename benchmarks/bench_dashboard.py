"""The dashboard's Act stream and the policy's step time on this machine.

It serves the dashboard in this process, opens a checkpoint on the embedded Panda scene,
starts the loop and counts, with a websocket client, the frames the Act page receives
(one per control step, every camera, mask tinted, plan drawn) over ``--seconds`` of
running (when the task is done, it resets and starts again; the pause is not counted); then it
times the policy alone (a query: chunk, plan and Progress Head, 4 flow steps; and a
Progress-Head reading) on an observation of the scene. With ``--screenshots DIR`` it also
saves PNGs of the Act page (after a click on an object) and of the Label page (``--dataset``)
from headless Chromium.

    MUJOCO_GL=egl python benchmarks/bench_dashboard.py --checkpoint RUN [--resolution 64]
        [--seconds 20] [--policy rain|mask-servo] [--screenshots docs/images --dataset DS]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import time
from pathlib import Path

import httpx
import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


async def _count_frames(url: str, client: httpx.Client, seconds: float) -> tuple[int, float]:
    """Frames of the first camera and the time the loop was running: when every subtask is
    done the loop stops, and it is reset and started again (the pause is not counted)."""
    import websockets

    n, active, last = 0, 0.0, None
    async with websockets.connect(url) as ws:
        while active < seconds:
            try:
                msg = await asyncio.wait_for(ws.recv(), timeout=1.0)
            except TimeoutError:
                last = None
                if not client.get("/api/act/state").json()["running"]:
                    for name in ("reset", "start"):
                        client.post("/api/act/command", json={"name": name}).raise_for_status()
                continue
            if isinstance(msg, bytes) and msg[0] == 0:
                now = time.monotonic()
                if last is not None:
                    n, active = n + 1, active + (now - last)
                last = now
    return n, active


def stream(server, act: dict, seconds: float) -> dict:
    c = httpx.Client(base_url=server.url, timeout=120)
    r = c.post("/api/act/open", json=act)
    r.raise_for_status()
    c.post("/api/act/command", json={"name": "start"}).raise_for_status()
    time.sleep(2.0)  # warm-up: first query, renderers
    n, active = asyncio.run(_count_frames(server.url.replace("http", "ws") + "/ws/act", c,
                                          seconds))  # fmt: skip
    state = c.get("/api/act/state").json()
    c.post("/api/act/command", json={"name": "pause"})
    return {"fps": n / active, "step_ms": state["step_ms"], "query_ms": state["query_ms"],
            "steps": state["env_steps"]}  # fmt: skip


def policy_times(checkpoint: str, resolution: int, n: int = 50) -> dict:
    import torch

    from rrs.dashboard.config import ActConfig
    from rrs.dashboard.live import open_live

    torch.set_num_threads(1)
    live = open_live(ActConfig(checkpoint=checkpoint, resolution=resolution))
    try:
        obs = live.env.observe()
        spec = live.registry[0]
        masks = live.env.target_masks(spec)
        out: dict[str, float] = {}
        for name, fn in (("query_ms", live.policy.predict), ("progress_ms", live.policy.progress)):
            fn(obs, spec.action_type, masks)
            times = []
            for _ in range(n):
                t0 = time.perf_counter()
                fn(obs, spec.action_type, masks)
                times.append(1e3 * (time.perf_counter() - t0))
            out[name] = statistics.median(times)
        return out
    finally:
        live.close()


def screenshots(server, out: Path, dataset: str | None) -> None:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.action_chains import ActionChains

    from annotators.point_prompt import centroid
    from examples import scene

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1180,720"):
        opts.add_argument(a)
    d = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    try:
        act = server.app.state.act
        act.command("reset")
        live = act.live
        name = "blue_block" if live.registry[0].target != "blue_block" else "green_cylinder"
        x, y = act.call(lambda: centroid(live.robot.instances("agentview")
                                         == scene.INSTANCE_IDS[name]))  # fmt: skip
        d.get(server.url + "/act")
        time.sleep(3)
        img = d.find_element("id", "cam-agentview")
        w, res = img.size["width"], live.config.resolution
        ActionChains(d).move_to_element_with_offset(
            img, round((x + 0.5) * w / res - w / 2), round((y + 0.5) * w / res - w / 2)
        ).click().perform()  # fmt: skip
        time.sleep(1)
        d.find_element("id", "btn-start").click()
        time.sleep(5)
        d.save_screenshot(str(out / "dashboard-act.png"))
        d.find_element("id", "btn-pause").click()
        if dataset:
            d.get(server.url + "/label")
            d.find_element("id", "dataset").send_keys(dataset)
            d.find_element("id", "btn-open").click()
            time.sleep(8)
            d.set_window_size(1180, 1000)
            label = server.app.state.label
            name = d.execute_script("return document.getElementById('object').value")
            seg = label.src.lerobot.hf_dataset.select_columns(["label.segmentation.agentview"])
            h, w = label.src.image_size("agentview")
            ids = np.asarray(seg[0]["label.segmentation.agentview"]).reshape(h, w)
            ys, xs = np.nonzero(ids == scene.INSTANCE_IDS[name])
            canvas = d.find_element("id", "boxes")
            s, half = canvas.size["width"] / w, canvas.size["width"] / 2
            ActionChains(d).move_to_element_with_offset(
                canvas, round(xs.min() * s - half) + 1, round(ys.min() * s - half) + 1
            ).click_and_hold().move_by_offset(round((xs.max() + 1 - xs.min()) * s),
                                              round((ys.max() + 1 - ys.min()) * s)
            ).release().perform()  # fmt: skip
            time.sleep(1)
            d.find_element("id", "btn-track").click()
            time.sleep(6)
            d.find_element("id", "frame").send_keys("\ue014" * 30)  # arrow right: frame 30
            time.sleep(2)
            d.save_screenshot(str(out / "dashboard-label.png"))
    finally:
        d.get("about:blank")
        d.quit()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--checkpoint", required=True, help="rrs train --out directory (Panda)")
    p.add_argument("--policy", default="rain", choices=("rain", "mask-servo"))
    p.add_argument("--resolution", type=int, default=64)
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--screenshots", type=Path, help="save the pages' PNGs here")
    p.add_argument("--dataset", help="dataset the Label page's screenshot opens")
    args = p.parse_args()

    from rrs.dashboard.config import DashboardConfig
    from rrs.dashboard.server import BackgroundServer

    act = {"checkpoint": args.checkpoint, "policy": args.policy, "resolution": args.resolution}
    print(f"load average before: {os.getloadavg()[0]:.1f} (cores: {os.cpu_count()})")
    with BackgroundServer(DashboardConfig(port=0)) as server:
        got = stream(server, act, args.seconds)
        print(f"Act stream ({args.policy}, {args.resolution} px, 2 cameras): "
              f"{got['fps']:.1f} frames/s over {args.seconds:.0f} s; loop tick "
              f"{got['step_ms']} ms, tick with a query {got['query_ms']} ms")  # fmt: skip
        if args.screenshots:
            args.screenshots.mkdir(parents=True, exist_ok=True)
            screenshots(server, args.screenshots, args.dataset)
            print(f"screenshots in {args.screenshots}")
    if args.policy == "rain":
        t = policy_times(args.checkpoint, args.resolution)
        print(f"policy step (1 torch thread): query {t['query_ms']:.1f} ms (chunk + plan + "
              f"progress, 4 flow steps), Progress-Head reading "
              f"{t['progress_ms']:.1f} ms")  # fmt: skip
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
