"""What each MuJoCo visual option costs the demo scenes' offscreen renders.

Per scene and resolution: milliseconds per frame (every camera, RGB only) of wall time, for
the shadow-map size and multisample count the scenes use (``examples.scene
.SHADOW_MAP_SIZE`` / ``MULTISAMPLES``), MuJoCo's usual 1024 px / 4x, smaller and larger maps
and shadows off; and the segmentation pass a simulation dataset adds. On a machine without
a GPU, ``MUJOCO_GL=egl`` renders with Mesa on the CPU. The last two columns are what the
simulators draw (``examples.sim``): the floor and table cast no shadow
(``scene.SHADOWLESS_GEOMS``), and the floor is left out of the segmentation pass.

    MUJOCO_GL=egl python benchmarks/bench_render_options.py [--frames 40] [--sizes 64 128]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

from examples import scene, so101_scene  # noqa: E402
from examples.sim import TabletopSim  # noqa: E402
from examples.so101_sim import So101Sim  # noqa: E402

#: (label, shadow map px, multisamples, shadows on)
OPTIONS = (("1024 px, 4x MSAA (before)", 1024, 4, True), ("1024 px, no MSAA", 1024, 0, True),
           ("512 px, no MSAA (scenes)", 512, 0, True), ("256 px, no MSAA", 256, 0, True),
           ("no shadows, no MSAA", 512, 0, False))  # fmt: skip


def frame_ms(model: mujoco.MjModel, cameras: list[str], size: int, frames: int,
             segmentation: bool = False) -> float:  # fmt: skip
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    renderer = mujoco.Renderer(model, size, size)
    if segmentation:
        renderer.enable_segmentation_rendering()
    try:
        for cam in cameras:  # warm-up: contexts, textures, shadow maps
            renderer.update_scene(data, cam)
            renderer.render()
        t0 = time.perf_counter()
        for _ in range(frames):
            for cam in cameras:
                renderer.update_scene(data, cam)
                renderer.render()
        return 1e3 * (time.perf_counter() - t0) / frames
    finally:
        renderer.close()


def sim_frame_ms(sim: TabletopSim, size: int, frames: int, segmentation: bool) -> float:
    """Like :func:`frame_ms`, through the simulator's ``render_rgb`` / ``render``."""
    mujoco.mj_forward(sim.model, sim.data)
    cams = [sim.model.camera(i).name for i in range(sim.model.ncam)]
    draw = sim.render if segmentation else sim.render_rgb
    for cam in cams:
        draw(cam, size)
    t0 = time.perf_counter()
    for _ in range(frames):
        for cam in cams:
            draw(cam, size)
    return 1e3 * (time.perf_counter() - t0) / frames


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--sizes", type=int, nargs="+", default=[64, 128])
    args = ap.parse_args()
    scenes = (("panda", scene.build_model), ("so101", so101_scene.build_model))
    print(f"ms per frame (every camera, wall time), MUJOCO_GL={os.environ['MUJOCO_GL']}")
    print(f"{'scene':6} {'px':>4} " + " ".join(f"{o[0]:>26}" for o in OPTIONS)
          + f" {'+ segmentation pass':>20} {'simulator RGB':>14}"
          + f" {'simulator RGB+seg':>18}")  # fmt: skip
    sims = {"panda": TabletopSim, "so101": So101Sim}
    for name, build in scenes:
        for size in args.sizes:
            cells = []
            for _, shadow, samples, shadows in OPTIONS:
                model = build()
                model.vis.quality.shadowsize, model.vis.quality.offsamples = shadow, samples
                if not shadows:
                    model.light_castshadow[:] = 0
                cams = [model.camera(i).name for i in range(model.ncam)]
                cells.append(frame_ms(model, cams, size, args.frames))
            model = build()
            cams = [model.camera(i).name for i in range(model.ncam)]
            seg = frame_ms(model, cams, size, args.frames, segmentation=True)
            with sims[name]() as sim:
                both = [sim_frame_ms(sim, size, args.frames, seg) for seg in (False, True)]
            print(f"{name:6} {size:>4} " + " ".join(f"{c:26.1f}" for c in cells) + f" {seg:20.1f}"
                  + f" {both[0]:14.1f} {both[1]:18.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
