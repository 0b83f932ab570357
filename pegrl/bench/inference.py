"""`pegrl bench inference` (pegrl.policies.formats): single-observation latency (p50, p99,
microseconds) of the exported controller module (raw SI observation -> action) in torch
eager mode, TorchScript and ONNX Runtime (one intra-op thread each, as a controller loop
runs it).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from pegrl.config import RecipeConfig, check_phase
from pegrl.core.extras import require
from pegrl.io import portable_path
from pegrl.policies.formats import (
    INPUT_NAME,
    STATE_INPUT_NAME,
    controller_inputs,
    controller_policy,
    load_torchscript,
    raw_observations,
    write_onnx,
    write_torchscript,
)
from pegrl.policies.sources import load_policy


def _latencies_us(fn: Any, inputs: list[Any], warmup: int) -> np.ndarray:
    for x in inputs[:warmup]:
        fn(x)
    out = np.empty(len(inputs))
    for i, x in enumerate(inputs):
        t0 = time.perf_counter()
        fn(x)
        out[i] = time.perf_counter() - t0
    return out * 1e6


def bench_inference(
    phase: str = "insert",
    calls: int = 2000,
    recipe: RecipeConfig | None = None,
    src: str = "pretrained",
    seed: int = 0,
    warmup: int = 200,
) -> dict[str, Any]:
    """p50 / p99 latency of one `(1, obs_dim)` call of the exported actor per runtime (a
    recurrent one with its `(1, 1, hidden)` state as the second input).

    `recipe`: unused (the policy `src` carries the recipe that defines its inputs); taken
    so that every bench has one signature."""
    require("pegrl bench inference", "onnx", "onnxruntime")
    import onnxruntime as ort  # an optional dependency (pegrl[export]): only this bench

    check_phase(phase)
    module = controller_policy(load_policy(src, phase))
    obs = raw_observations(phase, calls, seed)
    singles = [controller_inputs(module, torch.from_numpy(obs[i : i + 1])) for i in range(calls)]
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            onnx_path, ts_path = Path(tmp) / "a.onnx", Path(tmp) / "a.pt"
            write_onnx(module, singles[0][0], onnx_path)
            write_torchscript(module, singles[0][0], ts_path)
            scripted = load_torchscript(ts_path)
            opts = ort.SessionOptions()
            opts.intra_op_num_threads = opts.inter_op_num_threads = 1
            session = ort.InferenceSession(str(onnx_path), opts, providers=["CPUExecutionProvider"])
        with torch.inference_mode():
            times = {
                "torch_eager": _latencies_us(lambda x: module(*x), singles, warmup),
                "torchscript": _latencies_us(lambda x: scripted(*x), singles, warmup),
            }
        names = [INPUT_NAME, STATE_INPUT_NAME][: len(singles[0])]
        feeds = [dict(zip(names, (t.numpy() for t in x), strict=True)) for x in singles]
        times["onnxruntime"] = _latencies_us(lambda f: session.run(None, f), feeds, warmup)
    finally:
        torch.set_num_threads(threads)
    return {
        "phase": phase,
        "source": portable_path(src),
        "calls": calls,
        "threads": 1,
        "latency_us": {
            name: {"p50": float(np.percentile(t, 50)), "p99": float(np.percentile(t, 99))}
            for name, t in times.items()
        },
    }
