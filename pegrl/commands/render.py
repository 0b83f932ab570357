"""`pegrl render`: a headless mp4 of one deterministic episode with a force inset."""

from __future__ import annotations

import argparse

from pegrl.commands._args import SRC_HELP, add_recipe_args, add_seed, positive_int


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help="headless mp4 of one episode with a force inset",
        description="Render one deterministic episode (seed S) of a policy to an mp4 "
        "(MUJOCO_GL=egl). --phase assemble: SRC is the insert policy, --search the search "
        "policy.",
    )
    p.add_argument("src", metavar="SRC", help=SRC_HELP + " (assemble: the insert policy)")
    p.add_argument("--phase", choices=["search", "insert", "assemble"], default="insert",
                   help="the phase to play, or the whole assembly")  # fmt: skip
    p.add_argument("--out", required=True, metavar="FILE.mp4", help="output video (.mp4)")
    add_seed(p, 0)
    p.add_argument("--search", default=None, metavar="SRC",
                   help="assemble: the search policy (default: SRC if it is 'guide' or "
                   "'pretrained', else 'guide')")  # fmt: skip
    add_recipe_args(p)
    p.add_argument("--width", type=positive_int, default=640,
                   help="frame width, pixels (even; at most 3840x2160 a frame)")  # fmt: skip
    p.add_argument("--height", type=positive_int, default=480,
                   help="frame height, pixels (even; at most 3840)")  # fmt: skip
    p.add_argument("--fps", type=positive_int, default=30, help="video frame rate (at most 240)")
    p.add_argument("--json", action="store_true", help="print the episode's figures as JSON")


def run(args: argparse.Namespace) -> int:
    """`pegrl render SRC --phase search|insert|assemble --out out.mp4 [--seed S]
    [--recipe R] [key=value ...] [--json]`."""
    from pegrl.core.gl import check_gl_backend

    check_gl_backend()  # before dm_control loads (pegrl.evaluation.video imports it)
    from pegrl.commands._args import overrides_of
    from pegrl.evaluation.video import check_video_size, render_video
    from pegrl.io import writable_file

    check_video_size(args.width, args.height, args.fps)  # before the policy or the file
    writable_file(args.out, "--out", suffix=".mp4")
    overrides = overrides_of(args)
    import json

    from pegrl.commands._policy import check_recipe_use

    if args.phase == "assemble":
        search = args.search or (args.src if args.src in ("guide", "pretrained") else "guide")
        check_recipe_use([search, args.src], args.recipe)
    else:
        check_recipe_use([args.src], args.recipe)
    result = render_video(
        args.src,
        args.phase,
        args.out,
        fps=args.fps,
        seed=args.seed,
        width=args.width,
        height=args.height,
        search_src=args.search,
        recipe=args.recipe,
        overrides=overrides,
    )
    if args.json:
        print(json.dumps(result, sort_keys=True, default=str))
    else:
        ok = "success" if result.get("success") else f"failure ({result.get('failure', '-')})"
        print(f"pegrl: wrote {result['video']} ({result['frames']} frames, {ok})")
    return 0
