"""Hierarchical assembly (pegrl.evaluation.assembly) and policy loading/export
(pegrl.policies.sources)."""

from __future__ import annotations

import json
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from pegrl.cli import main
from pegrl.config import load_recipe
from pegrl.errors import PegrlError
from pegrl.evaluation.assembly import Assembly, evaluate_assembly, load_pair, run_assembly_episode
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.export import write_model_dir
from pegrl.policies.sources import MODEL_FILE, build_actor, load_policy, read_model_meta


def _physics_snapshot(physics) -> dict[str, np.ndarray]:
    d = physics.data
    return {
        "qpos": d.qpos.copy(),
        "qvel": d.qvel.copy(),
        "act": d.act.copy(),
        "ctrl": d.ctrl.copy(),
        "time": np.array([d.time]),
    }


def test_handover_keeps_physics_state() -> None:
    search, insert = load_pair("guide", "guide")
    with Assembly(search, insert, seed=0) as asm:
        handovers = 0
        for seed in range(4):
            asm.seed(seed)
            td_s = rollout_episode(asm.search_env, search.module, None, asm.cfg.search.max_steps)
            if not bool(td_s["next", "success"][-1]):
                continue
            assert asm.task.phase == "search" and asm.task.steps == td_s.shape[0]
            before = _physics_snapshot(asm.physics)
            td0 = asm.insert_env.reset()  # the hand-over
            after = _physics_snapshot(asm.physics)
            for key in before:
                np.testing.assert_array_equal(before[key], after[key], err_msg=key)
            assert before["time"][0] > 0.0  # no reset: physics time goes on
            task = asm.task
            assert task.phase == "insert" and task.steps == 0 and not task.success
            assert asm.composer_env._n_sub_steps == round(
                asm.cfg.insert.control_period / asm.cfg.sim.physics.timestep
            )
            # insert observation [pz, ...] of the very state search ended in
            torch.testing.assert_close(td0["position"], td_s["next", "position"][-1])
            pz_scale = asm.cfg.insert.observation_scale[0]
            assert float(td0["observation"][0]) == pytest.approx(
                float(td_s["next", "position"][-1][2]) * pz_scale, rel=1e-5
            )
            # the insert phase steps with a 5-dim action and the insert control period
            td1 = asm.insert_env.step(insert.module(td0))
            assert td1["action"].shape[-1] == 5
            assert asm.physics.data.time == pytest.approx(
                after["time"][0] + asm.cfg.insert.control_period
            )
            handovers += 1
            if handovers == 2:
                break
        assert handovers >= 1, "the guide found the chamfer in none of 4 searches"
        # a new episode starts from the search phase again
        asm.seed(100)
        asm.search_env.reset()
        assert asm.task.phase == "search" and asm.physics.data.time == 0.0


def test_assemble_cli_json(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["assemble", "--search", "guide", "--insert", "guide", "--episodes", "2",
               "--seed", "3", "--json"])  # fmt: skip
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["episodes"] == 2 and 0.0 <= out["success_rate"] <= 1.0
    for key in ("search", "insert", "peak_force_n", "failure_reasons", "per_episode"):
        assert key in out
    # seeds 3, 4: the training range; the scene: the defaults' nominal one, from the search
    # phase's own start (+-9 mm, +-0.5 deg per axis)
    assert out["seed_range"] == "training"
    assert out["scene"]["friction"] == 0.05 and out["scene"]["clearance"] == pytest.approx(2.5e-5)
    assert out["scene"]["start_lateral"] == {"per_axis": 0.009}
    for ep in out["per_episode"]:
        assert ep["search"]["steps"] >= 1
        if ep["insert"] is None:
            assert ep["failure"].startswith("search:") and not ep["success"]
        else:
            assert ep["search"]["success"] and ep["handover_time_s"] > 0
            assert ep["success"] == ep["insert"]["success"]
            assert (ep["failure"] is None) == ep["success"]


def test_export_and_load_tiny_actor(tmp_path, monkeypatch: pytest.MonkeyPatch) -> None:
    cfg = load_recipe(None, ["phase=insert", "train.network.actor_hidden=[8,8]", "seed=7"])
    actor = build_actor(cfg, "insert")
    out = write_model_dir(tmp_path / "models" / "insert", cfg, "insert", actor.state_dict(),
                          run="tiny", evaluation={"success_rate": 0.5})  # fmt: skip
    meta = read_model_meta(out)
    assert meta["phase"] == "insert" and meta["seed"] == 7 and meta["evaluation"]
    assert set(p.name for p in out.iterdir()) == {"actor.pt", "policy.yaml"}
    monkeypatch.setenv("PEGRL_MODELS_DIR", str(tmp_path / "models"))
    loaded = load_policy("pretrained", "insert")
    assert loaded.kind == "model" and loaded.cfg.train.network.actor_hidden == [8, 8]
    obs = torch.randn(4, 6)
    a = actor(TensorDict({"observation": obs}, [4]))["action"]
    b = loaded.module(TensorDict({"observation": obs}, [4]))["action"]
    torch.testing.assert_close(a, b)
    # the same transform chain as make_env builds
    env = loaded.build_env(seed=0)
    try:
        names = [type(t).__name__ for t in env.transform]
        assert names == [type(t).__name__ for t in loaded.transforms()]
    finally:
        env.close()
    with pytest.raises(PegrlError, match="not a search policy|search policy"):
        load_policy(out, "search")
    # corrupt and missing model files: one-line errors
    (out / MODEL_FILE).write_bytes(b"not a torch file")
    with pytest.raises(PegrlError) as exc:
        load_policy(out, "insert")
    assert "corrupt" in str(exc.value) and "\n" not in str(exc.value)
    (out / MODEL_FILE).unlink()
    with pytest.raises(PegrlError, match="missing"):
        load_policy(out, "insert")
    with pytest.raises(PegrlError, match="neither a folder"):
        load_policy(tmp_path / "nope", "insert")


def test_export_command_from_run(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    from pegrl.config import save_recipe
    from pegrl.runs.folder import save_checkpoint

    cfg = load_recipe(None, ["phase=insert", "name=tiny", "train.network.actor_hidden=[8,8]"])
    run = tmp_path / "runs" / "tiny"
    run.mkdir(parents=True)
    save_recipe(cfg, run / "config.yaml")
    actor = build_actor(cfg, "insert")
    save_checkpoint(run / "checkpoint.pt", {"actor": actor.state_dict(), "counters": {"frames": 5}})
    final = {"success_rate": 1.0, "episodes": 3, "commit": "abc123"}  # the training code
    (run / "final_eval.json").write_text(json.dumps(final))
    assert main(["export", str(run), "--out", str(tmp_path / "m")]) == 0
    meta = read_model_meta(tmp_path / "m")
    assert meta["run"] == "tiny" and meta["frames"] == 5
    assert meta["evaluation"] == {"success_rate": 1.0, "episodes": 3}
    assert meta["commit"] == "abc123"
    from_run = load_policy(run, "insert").module.state_dict()
    from_model = load_policy(tmp_path / "m", "insert").module.state_dict()
    for k, v in from_run.items():
        torch.testing.assert_close(v, from_model[k])
    assert main(["export", str(tmp_path / "missing"), "--out", str(tmp_path / "x")]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_assembly_with_exported_insert_actor(tmp_path) -> None:
    """An exported (random) insert actor acts in the assembly behind the search guide: the
    insert phase's actions are that actor's on the observations the phase saw, and the
    episode's outcome agrees with its records."""
    cfg = load_recipe(None, ["phase=insert", "train.network.actor_hidden=[8,8]"])
    actor = build_actor(cfg, "insert")
    out = write_model_dir(tmp_path / "ins", cfg, "insert", actor.state_dict())
    search, insert = load_pair("guide", str(out))
    assert insert.kind == "model" and search.cfg.sim == insert.cfg.sim
    steps: dict[str, list] = {"search": [], "insert": []}

    def keep(phase, env, td) -> None:
        if "next" in td.keys():  # noqa: SIM118 (a TensorDict has no `in`)
            steps[phase].append(td.copy())

    with Assembly(search, insert, seed=1) as asm:
        episode = run_assembly_episode(asm, 1, callback=keep)
    assert episode.search.success and episode.insert is not None  # the guide hands over
    assert len(steps["search"]) == episode.search.steps
    assert len(steps["insert"]) == episode.insert.steps <= cfg.insert.max_steps
    seen = torch.stack(steps["insert"])
    with torch.no_grad():
        expected = actor(TensorDict({"observation": seen["observation"]}, seen.shape))["action"]
    torch.testing.assert_close(seen["action"], expected)
    assert episode.success == episode.insert.success == bool(seen["next", "success"][-1])
    if episode.success:
        assert episode.failure is None
    else:
        assert episode.failure == f"insert:{episode.insert.failure}"
        if episode.insert.abort_reason == 0:  # neither success nor abort: the step limit
            assert episode.insert.truncated and episode.insert.steps == cfg.insert.max_steps
    # evaluate_assembly runs the very same episode from the same seed
    res = evaluate_assembly(search, insert, episodes=1, seed=1)
    assert res["episodes"] == 1 and res["policies"]["insert"]["kind"] == "model"
    assert res["per_episode"][0] == episode.as_dict()
