"""`pegrl render SRC --phase search|insert|assemble --out out.mp4 [--seed S]`: a headless
video of one deterministic episode (MUJOCO_GL=egl).

- Each frame (`FrameLayout`): on top, a wide view of the whole arm above the block (left)
  beside the scene camera `hole_closeup` (right); below them, the wrist force trace (Fx,
  Fy, Fz against simulated time; its time axis doubles as the episode goes on, so it spans
  the episode, not the phase's step limit) and a text panel with the phase and step, pz,
  the height above the goal (mm), and |F| (N). Nothing is drawn over the camera views, so
  the plot never hides the hole block.
- The hole block is drawn cut away: its pieces on the close-up's side of the hole axis are
  hidden in the rendering only (their rgba alpha is 0; collisions are untouched), so the
  peg is visible inside the bore.
- Simulated time plays at one rate: each agent step is held for `hold_frames` frames, its
  control period over the shortest (insert 5 ms: 1 frame; search 50 ms: 10 frames), so
  the 20-step search is on screen long enough to follow (at 30 fps, 150 ms of simulated
  time per second of video).
- Size cap: at most `max_frames` frames (`MAX_FRAMES`, 60 s at 30 fps, by default); a
  longer episode's video stops there and ends on the episode's final state (its last
  frame), and the result says `video_capped`. The frame count bounds the file: about
  1 kB a frame at 640x480 (an assembly of the shipped policies: 211 frames, 190 kB), so
  a capped video stays near 2 MB.
- The plot's background (axes, labels, legend) is drawn once with matplotlib; the trace is
  then drawn into it with numpy one segment per step, so the plot costs microseconds.
- `--phase assemble`: SRC is the insert policy, `--search` the search policy (default:
  SRC itself when it is a name such as `guide` or `pretrained`, else `guide`); a grey
  vertical line marks the hand-over.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import imageio.v2 as imageio
import numpy as np
from dm_control.mujoco.engine import MovableCamera
from tensordict import TensorDictBase

from pegrl.config import PHASES, load_recipe
from pegrl.core.gl import check_gl_backend
from pegrl.errors import PegrlError
from pegrl.evaluation.assembly import Assembly, load_pair, run_assembly_episode
from pegrl.evaluation.episodes import episode_record, rollout_episode
from pegrl.evaluation.panels import ForceOverlay, FrameLayout, TextPanel
from pegrl.io import writable_file
from pegrl.policies.sources import GUIDE, SHIPPED_NAMES, load_policy
from pegrl.runs.folder import CHECKPOINT_FILE, CONFIG_FILE, load_checkpoint
from pegrl.sim.phases import INSERT

CAMERA = "hole_closeup"
ASSEMBLE = "assemble"
"""The render phase of a whole assembly episode (search, hand-over, insert)."""
RENDER_PHASES = (*PHASES, ASSEMBLE)
MAX_FRAMES = 1800
"""The default cap on a video's frames (60 s at 30 fps)."""
MAX_SIDE = 3840
MAX_PIXELS = 3840 * 2160
"""The largest video: 4K UHD (25 MB a frame in memory, against 192 MB at 8000 x 8000, which
took over 10 minutes and 17 GB between pegrl and ffmpeg)."""
MAX_FPS = 240


def check_video_size(width: int, height: int, fps: int = 30) -> None:
    """A one-line `PegrlError` for a frame size or rate that is not a video (odd, under 16
    pixels) or that would exhaust the machine (over `MAX_SIDE`, `MAX_PIXELS`, `MAX_FPS`),
    checked before anything is loaded or written."""
    if width < 16 or height < 16 or width % 2 or height % 2:
        raise PegrlError(f"video size must be even and >= 16 pixels, got {width}x{height}")
    if max(width, height) > MAX_SIDE or width * height > MAX_PIXELS:
        raise PegrlError(
            f"video size {width}x{height} is over the limit of {MAX_SIDE} pixels a side and "
            f"{MAX_PIXELS:,} pixels a frame (3840x2160)"
        )
    if not 1 <= fps <= MAX_FPS:
        raise PegrlError(f"fps must be in [1, {MAX_FPS}], got {fps}")


def hold_frames(cfg: Any) -> dict[str, int]:
    """Frames per agent step of each phase: the phase's control period over the shortest
    one (search 50 ms / insert 5 ms: 10), so that the video plays simulated time at one
    rate and the 20-step search lasts as long on screen as 200 insert steps."""
    periods = {p: float(cfg.phase_config(p).control_period) for p in PHASES}
    shortest = min(periods.values())
    return {p: max(1, int(round(v / shortest))) for p, v in periods.items()}


class EpisodeRenderer:
    """Composes one frame per agent step (held `hold[phase]` frames): the wide camera and
    the close-up side by side, the force plot and the text panel below (`FrameLayout`).

    `max_frames` caps the video's length (its size follows: at most `max_frames` frames of
    `width` x `height`); the last frame is kept for the episode's final state, so a capped
    video still ends on the outcome. `finish()` emits that frame.
    """

    def __init__(
        self,
        sink: Callable[[np.ndarray], None],
        width: int,
        height: int,
        t_max: float,
        f_max: float,
        max_frames: int | None = None,
        cutaway: bool = True,
        hold: dict[str, int] | None = None,
        wide_pose: dict[str, Any] | None = None,
    ) -> None:
        self.sink = sink
        self.width, self.height = width, height
        self.layout = FrameLayout(width, height)
        plot_h, plot_w = FrameLayout.size(self.layout.plot)
        self.overlay = ForceOverlay(plot_w, plot_h, t_max, f_max)
        text_h, text_w = FrameLayout.size(self.layout.text)
        self.text = TextPanel(text_w, text_h)
        if max_frames is not None and max_frames < 2:
            raise PegrlError(f"max_frames must be >= 2 (one for the final state), got {max_frames}")
        self.max_frames = max_frames
        self.cutaway = cutaway
        self.hold = hold or {}
        self.wide_pose = wide_pose
        self.frames = 0
        self.capped = False
        """True when frames were left out to keep within `max_frames`."""
        self._prepared_physics: int | None = None
        self._wide: Any = None
        self._state: tuple[str, int, float, float, float] = ("", 0, 0.0, 0.0, 0.0)
        """(phase, step, pz in m, |F| in N, simulated time in s) of the last step."""

    def _prepare(self, physics: Any, task: Any) -> None:
        """Offscreen buffer large enough; hole pieces on the close-up's side hidden; the
        wide camera placed."""
        key = id(physics.model.ptr)
        if self._prepared_physics == key:
            return
        vis = physics.model.vis.global_
        if vis.offwidth < self.width or vis.offheight < self.height:
            vis.offwidth = max(vis.offwidth, self.width)
            vis.offheight = max(vis.offheight, self.height)
        try:
            cam = physics.model.name2id(CAMERA, "camera")
        except Exception:
            raise PegrlError(f"the scene has no camera {CAMERA!r}") from None
        if self.cutaway:
            ids = np.array(physics.bind(task.hole.mjcf_model.find_all("geom")).element_id)
            axis = task.origin
            towards = physics.data.cam_xpos[cam] - axis
            towards[2] = 0.0
            rel = physics.data.geom_xpos[ids] - axis
            front = rel[:, :2] @ towards[:2] > 1e-4 * np.linalg.norm(towards[:2])
            physics.model.geom_rgba[ids[front], 3] = 0.0
        view_h, view_w = FrameLayout.size(self.layout.wide)
        self._wide = MovableCamera(physics, view_h, view_w)
        self._wide.set_pose(**(self.wide_pose or wide_camera_pose(task.origin)))
        self._prepared_physics = key

    def compose(self, wide: np.ndarray, closeup: np.ndarray) -> np.ndarray:
        """The frame from the two camera images (each of its box's size), the plot and the
        text of the last step."""
        frame = np.empty((self.height, self.width, 3), dtype=np.uint8)
        lay = self.layout
        for box, image in (
            (lay.wide, wide),
            (lay.closeup, closeup),
            (lay.plot, self.overlay.image),
            (lay.text, self.text.draw(self.text.lines(*self._state))),
        ):
            frame[box[0] : box[1], box[2] : box[3]] = image
        return frame

    def _render(self, physics: Any, task: Any) -> np.ndarray:
        self._prepare(physics, task)
        view_h, close_w = FrameLayout.size(self.layout.closeup)
        closeup = physics.render(view_h, close_w, camera_id=CAMERA)
        return self.compose(self._wide.render(), closeup)

    def __call__(
        self,
        physics: Any,
        task: Any,
        td: TensorDictBase,
        phase: str | None = None,
        mark: bool = False,
    ) -> None:
        """Add the step's point to the trace and, within `max_frames`, emit its frames."""
        t = float(physics.data.time)
        force, position = _state_of(td)
        phase = phase or task.phase
        self._state = (phase, int(task.steps), float(position[2]), float(np.linalg.norm(force)), t)
        if mark:
            self.overlay.mark(t)
        self.overlay.add(t, force)
        room = None if self.max_frames is None else self.max_frames - 1 - self.frames
        n = self.hold.get(phase, 1)
        if room is not None and room < n:
            self.capped = True
            n = max(0, room)
        if n == 0:
            return
        frame = self._render(physics, task)
        for _ in range(n):
            self.sink(frame)
        self.frames += n

    def finish(self, physics: Any, task: Any) -> None:
        """The episode's final frame when the cap left it out."""
        if self.capped:
            self.sink(self._render(physics, task))
            self.frames += 1


def wide_camera_pose(hole_origin: np.ndarray) -> dict[str, Any]:
    """The wide view: looking at the point between the arm's base (the world origin) and
    the hole, from the front left, so the whole arm and the block are in view."""
    origin = np.asarray(hole_origin, dtype=float)
    lookat = 0.55 * origin + np.array([0.0, 0.0, 0.22])
    return {"lookat": lookat, "distance": 1.05, "azimuth": 230.0, "elevation": -15.0}


def _state_of(td: TensorDictBase) -> tuple[np.ndarray, np.ndarray]:
    """The step's force (N) and tip position (m): the outcome of a step, the reset state's
    before any."""
    keys = td.keys(include_nested=True)
    src = td["next"] if ("next", "force") in keys else td
    return (
        src["force"].reshape(-1).double().numpy(),
        src["position"].reshape(-1).double().numpy(),
    )


def render_episode(
    src: str,
    phase: str,
    sink: Callable[[np.ndarray], None],
    *,
    seed: int = 0,
    width: int = 640,
    height: int = 480,
    search_src: str | None = None,
    recipe: str | None = None,
    overrides: Sequence[str] | None = None,
    max_frames: int | None = MAX_FRAMES,
    cutaway: bool = True,
) -> dict[str, Any]:
    """Render one deterministic episode of `src` frame by frame into `sink`; returns the
    episode's figures (as `pegrl eval` / `pegrl assemble` report them) plus `frames`."""
    check_gl_backend()
    if phase not in RENDER_PHASES:
        raise PegrlError(f"unknown render phase {phase!r}: expected {', '.join(RENDER_PHASES)}")
    check_video_size(width, height)
    if phase == ASSEMBLE:
        if search_src is None:
            search_src = src if src in (GUIDE, *SHIPPED_NAMES) else GUIDE
        pair = load_pair(search_src, src, recipe)
        search, insert = (p.with_overrides(overrides) for p in pair)
        with Assembly(search, insert, seed) as asm:
            cfg = asm.cfg
            t_max = cfg.search.max_steps * cfg.search.control_period + (
                cfg.insert.max_steps * cfg.insert.control_period
            )
            f_max = max(cfg.search.force_abort, cfg.insert.force_abort)
            renderer = EpisodeRenderer(
                sink, width, height, t_max, f_max, max_frames, cutaway, hold_frames(cfg)
            )

            def on_phase_step(ph: str, env: Any, td: TensorDictBase) -> None:
                is_reset = "next" not in td.keys()  # noqa: SIM118 (a TensorDict has no `in`)
                hand_over = is_reset and ph == INSERT.name
                renderer(asm.physics, asm.task, td, phase=ph, mark=hand_over)

            out = run_assembly_episode(asm, seed, callback=on_phase_step).as_dict()
            renderer.finish(asm.physics, asm.task)
    else:
        policy = load_policy(src, phase, recipe=recipe).with_overrides(overrides)
        pc = policy.cfg.phase_config(phase)
        renderer = EpisodeRenderer(
            sink, width, height, pc.max_steps * pc.control_period, pc.force_abort, max_frames,
            cutaway, hold_frames(policy.cfg),
        )  # fmt: skip
        env = policy.build_env(seed)
        try:
            composer_env = env.base_env.composer_env

            def on_step(e: Any, td: TensorDictBase) -> None:
                renderer(composer_env.physics, composer_env.task, td, phase=phase)

            td = rollout_episode(env, policy.module, seed, pc.max_steps, callback=on_step)
            renderer.finish(composer_env.physics, composer_env.task)
            duration = float(composer_env.physics.data.time)
            out = episode_record(td, seed, composer_env.task, duration).as_dict()
        finally:
            env.close()
    out["frames"] = renderer.frames
    out["video_capped"] = renderer.capped
    out["phase"] = phase
    return out


def render_video(
    src: str,
    phase: str,
    out: str | Path,
    *,
    fps: int = 30,
    **kwargs: Any,
) -> dict[str, Any]:
    """Render an episode to an mp4 file (H.264 through imageio-ffmpeg)."""
    out = Path(out)
    # before any frame is rendered: ffmpeg would fail only at the end, with a broken pipe
    writable_file(out, "video path", suffix=".mp4")
    check_video_size(kwargs.get("width", 640), kwargs.get("height", 480), fps)
    writer = imageio.get_writer(
        str(out), fps=fps, codec="libx264", quality=7, macro_block_size=1,
        ffmpeg_log_level="error", pixelformat="yuv420p",
    )  # fmt: skip
    try:
        result = render_episode(src, phase, writer.append_data, **kwargs)
    finally:
        writer.close()
    result["video"] = str(out)
    result["fps"] = fps
    return result


def eval_video(run_dir: str | Path, seed: int, guide: bool = False) -> dict[str, Any]:
    """`pegrl eval RUN --video`: render evaluation episode `seed` of the run's actor (or
    the guide) to `RUN/videos/eval-<policy>-seed<seed>.mp4` and, when the run logs to wandb
    (`train.logger.backend: wandb`), log it to the run's wandb run as `eval/video`
    (offline unless WANDB_MODE=online). Returns where it went."""
    run_dir = Path(run_dir)
    cfg = load_recipe(run_dir / CONFIG_FILE)
    who = GUIDE if guide else "actor"
    out = run_dir / "videos" / f"eval-{who}-seed{seed}.mp4"
    src = GUIDE if guide else str(run_dir)
    result = render_video(src, cfg.phase, out, seed=seed, width=480, height=360,
                          recipe=str(run_dir / CONFIG_FILE) if guide else None)  # fmt: skip
    result["wandb"] = False
    if cfg.train.logger.backend == "wandb":
        import wandb  # only runs that log to wandb pay for its import

        counters = load_checkpoint(run_dir / CHECKPOINT_FILE).get("counters") or {}
        run = wandb.init(
            project=cfg.train.logger.project,
            id=counters.get("run_id") or None,
            resume="allow",
            dir=str(run_dir),
            mode="online" if os.environ.get("WANDB_MODE") == "online" else "offline",
            name=cfg.name,
        )
        try:
            run.log({"eval/video": wandb.Video(str(out), format="mp4"), "eval/video_seed": seed})
        finally:
            run.finish()
        result["wandb"] = True
    return result
