"""Probe a pegrl insert checkpoint for the HEIGHT-abort collapse (docs/journal/,
"Why the robust recipe collapses").

    python investigations/collapse/probe.py CHECKPOINT [CHECKPOINT ...] --out DIR

For each checkpoint (the run's checkpoint.pt, or a copy taken during a run):

- the critic's Q(s, a) = min of the twin online critics, along vz in [-1, 1] with the other
  action components at pi(s), at the start state (tared: [1, 0, 0, 0, 0, 0]) and at
  replay states grouped by where the peg is (free space above the chamfer, in contact);
- the actor's pre-tanh vz, tanh'(x), and the two actor-loss gradients on vz at pi(s):
  the Q term's d(lambda Q)/d vz and the anchor's 2 w (pi_vz - guide_vz), each times tanh'
  (what reaches the pre-tanh output);
- the replay buffer's composition in time order (abort / success / truncation shares per
  2,000 frames) and the share of the prioritised sampling mass on abort transitions;
- the step reward in free space vs in contact (replay).

Writes DIR/<name>-q_vz.csv, DIR/summary.csv (one row per checkpoint and state group) and
DIR/q_vz.png. Reads only the checkpoint; builds no env.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.data import Bounded

import pegrl  # noqa: F401  (import order: triton before dm_control)
from pegrl.agents.networks import make_actor, make_critic
from pegrl.config import recipe_from_dict
from pegrl.envs.chain import observation_scale
from pegrl.envs.guide_policy import GuidePolicy
from pegrl.sim.phases import get_phase

VZ = 2  # the descent axis of the insert action [vx, vy, vz, wx, wy]


def load(path: Path):
    s = torch.load(path, weights_only=False, map_location="cpu")
    cfg = recipe_from_dict(s["config"], str(path))
    spec = get_phase("insert")
    aspec = Bounded(-1.0, 1.0, shape=(spec.action_dim,))
    actor = make_actor(cfg, spec.obs_dim, aspec)
    critics = [make_critic(cfg, spec.obs_dim, spec.action_dim) for _ in range(2)]
    actor.load_state_dict(s["actor"])
    # The trained critics are the loss's `qvalue_network_params` (stacked twins): the
    # checkpoint's "critic" entry holds the modules TD3Loss copied its parameters from,
    # i.e. the pretrained critics (checked: they differ from the loss's by up to 1.9).
    loss = s["updater"]["loss"] if s["updater"] is not None else None
    if loss is None:
        torch.nn.ModuleList(critics).load_state_dict(s["critic"])
    else:
        prefix = "qvalue_network_params."
        for j, c in enumerate(critics):
            c.load_state_dict(
                {k[len(prefix) :]: v[j] for k, v in loss.items() if k.startswith(prefix)}
            )
    return s, cfg, actor, critics


def q_min(critics, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
    qs = [
        c(TensorDict(observation=obs, action=act, batch_size=obs.shape[:1]))["state_action_value"]
        for c in critics
    ]
    return torch.minimum(*qs).squeeze(-1)


def actor_parts(actor, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(pre-tanh output, action)."""
    mlp, head = actor.module[0], actor.module[1]
    x = mlp(obs)
    return x, head(x)


def groups(data: TensorDict, scale_pz: float, n: int = 256) -> dict[str, torch.Tensor]:
    """Replay observations by where the peg is: free space (|F| < 1 N, pz above the chamfer
    top - 0.5 mm), contact on the chamfer (|F| >= 5 N, pz > bore top 26.5 mm), in the bore."""
    obs = data["observation"]
    pz = obs[:, 0] / scale_pz  # m
    f = obs[:, 1:4].norm(dim=-1) / 0.02  # N
    g = torch.Generator().manual_seed(0)
    out = {"start": torch.tensor([[1.0, 0, 0, 0, 0, 0]])}
    masks = {
        "free": (f < 1.0) & (pz > 0.028),
        "chamfer_contact": (f >= 5.0) & (pz > 0.0265),
        "bore": pz < 0.025,
    }
    for name, m in masks.items():
        idx = torch.nonzero(m).squeeze(-1)
        if len(idx):
            pick = idx[torch.randperm(len(idx), generator=g)[:n]]
            out[name] = obs[pick]
    return out


def probe(path: Path, out: Path, tag: str, rows: list[dict]) -> dict[str, np.ndarray]:
    s, cfg, actor, critics = load(path)
    frames = s["counters"]["frames"]
    guide = GuidePolicy("insert", cfg)
    data = s["replay"]["data"]
    scale_pz = float(observation_scale(cfg, "insert")[0])
    w_vz = float(cfg.train.loss.guide_bc_descent_weight)
    alpha = float(cfg.train.loss.guide_bc_alpha)
    vz_grid = torch.linspace(-1, 1, 41)
    curves: dict[str, np.ndarray] = {}
    # lambda of the actor loss, as in the run: alpha / mean|Q(s, pi(s))| over a replay batch
    sample = data["observation"][
        torch.randperm(len(data), generator=torch.Generator().manual_seed(1))[:1024]
    ]
    with torch.no_grad():
        lam = alpha / q_min(critics, sample, actor_parts(actor, sample)[1]).abs().mean()
    for name, obs in groups(data, scale_pz).items():
        with torch.no_grad():
            x, pi = actor_parts(actor, obs)
            g_act = guide(TensorDict(observation=obs.clone(), batch_size=obs.shape[:1]))["action"]
            qs = []
            for vz in vz_grid:
                a = pi.clone()
                a[:, VZ] = vz
                qs.append(q_min(critics, obs, a).mean())
            q_curve = torch.stack(qs).numpy()
            a_g = pi.clone()
            a_g[:, VZ] = g_act[:, VZ]
            q_guide_vz = q_min(critics, obs, a_g).mean().item()
            q_guide = q_min(critics, obs, g_act).mean().item()
            q_pi = q_min(critics, obs, pi).mean().item()
        a = pi.clone().requires_grad_(True)
        q = q_min(critics, obs, a).sum()
        (dq,) = torch.autograd.grad(q, a)
        dtanh = 1 - torch.tanh(x[:, VZ]) ** 2
        dq_vz = dq[:, VZ].detach()
        bc_vz = 2 * w_vz * (pi[:, VZ] - g_act[:, VZ])
        curves[name] = q_curve
        rows.append(
            {
                "checkpoint": tag,
                "frames": frames,
                "states": name,
                "n": len(obs),
                "pi_vz": pi[:, VZ].mean().item(),
                "guide_vz": g_act[:, VZ].mean().item(),
                "pre_tanh_vz": x[:, VZ].mean().item(),
                "dtanh_vz": dtanh.mean().item(),
                "q_pi": q_pi,
                "q_guide_vz": q_guide_vz,
                "q_guide": q_guide,
                "q_vz_min": float(q_curve[0]),
                "q_vz_plus1": float(q_curve[-1]),
                "argmax_vz": float(vz_grid[int(np.argmax(q_curve))]),
                "dQ_dvz": dq_vz.mean().item(),
                "lambda": lam.item(),
                "grad_q_term_vz": (lam * dq_vz).mean().item(),
                "grad_anchor_vz": bc_vz.mean().item(),
                # what reaches the pre-tanh output: descent of the actor loss on x_vz
                "net_pull_pre_tanh": ((-lam * dq_vz + bc_vz) * dtanh).mean().item(),
            }
        )
        with open(out / f"{tag}-q_vz.csv", "a", newline="") as fh:
            w = csv.writer(fh)
            for vz, qv in zip(vz_grid.tolist(), q_curve.tolist(), strict=True):
                w.writerow([name, f"{vz:.2f}", f"{qv:.5f}"])
    # the buffer: outcome shares over time (storage order = collection order below capacity)
    nxt = data["next"]
    term = nxt["terminated"].squeeze(-1)
    succ = nxt["success"].squeeze(-1)
    trunc = nxt["truncated"].squeeze(-1)
    abort = term & ~succ
    rew = nxt["reward"].squeeze(-1)
    obs = data["observation"]
    f = obs[:, 1:4].norm(dim=-1) / 0.02
    pz = obs[:, 0] / scale_pz
    sampler = s["replay"]["sampler"]
    prio = None
    if "_sum_tree" in sampler:
        tree = sampler["_sum_tree"]
        prio = torch.as_tensor(np.asarray([tree[i] for i in range(len(data))]))
    with open(out / f"{tag}-buffer.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "frames_from",
                "frames_to",
                "episodes_ended",
                "abort",
                "success",
                "truncated",
                "guided_share",
                "abort_prio_share",
            ]
        )
        for lo in range(0, len(data), 1500):
            hi = min(lo + 1500, len(data))
            ended = int((term[lo:hi] | trunc[lo:hi]).sum())
            share = ""
            if prio is not None:
                p = prio[lo:hi]
                share = f"{float(p[abort[lo:hi]].sum() / p.sum()):.4f}"
            w.writerow(
                [
                    lo,
                    hi,
                    ended,
                    int(abort[lo:hi].sum()),
                    int(succ[lo:hi].sum()),
                    int(trunc[lo:hi].sum()),
                    f"{float(data['guided'][lo:hi].float().mean()):.3f}",
                    share,
                ]
            )
    calibration(
        critics, data, float(cfg.train.loss.normalized_gamma), out / f"{tag}-calibration.csv"
    )
    free = (f < 1.0) & (pz > 0.028) & ~term
    contact = (f >= 5.0) & (pz > 0.0265) & ~term
    rows.append(
        {
            "checkpoint": tag,
            "frames": frames,
            "states": "buffer",
            "n": len(data),
            "abort_share_rows": float(abort.float().mean()),
            "abort_prio_share": float(prio[abort].sum() / prio.sum()) if prio is not None else "",
            "reward_free_mean": float(rew[free].mean()) if free.any() else "",
            "reward_chamfer_contact_mean": float(rew[contact].mean()) if contact.any() else "",
        }
    )
    return curves


def calibration(critics, data: TensorDict, g: float, path: Path) -> None:
    """The critic against the data: Q_min(s, a) of the buffer's transitions k steps before
    an abort (or a success), over the last half of the buffer, beside the data's own
    normalised return (eq. 13 run backwards over the episode: G = r at the terminal step,
    G = (r + g G') / (1 + g) before it; truncated episodes are left out)."""
    nxt = data["next"]
    term = nxt["terminated"].squeeze(-1).numpy()
    trunc = nxt["truncated"].squeeze(-1).numpy()
    succ = nxt["success"].squeeze(-1).numpy()
    r = nxt["reward"].squeeze(-1).numpy().astype(np.float64)
    n = len(r)
    ret = np.full(n, np.nan)
    k = np.full(n, -1)
    outcome = np.zeros(n, int)  # 1 abort, 2 success
    for i in range(n - 1, -1, -1):
        if term[i]:
            ret[i], k[i], outcome[i] = r[i], 0, 1 + int(succ[i])
        elif not trunc[i] and i + 1 < n and k[i + 1] >= 0:
            ret[i] = (r[i] + g * ret[i + 1]) / (1 + g)
            k[i], outcome[i] = k[i + 1] + 1, outcome[i + 1]
    with torch.no_grad():
        q = q_min(critics, data["observation"], data["action"]).numpy()
    late = np.arange(n) >= n // 2
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["outcome", "steps_to_end", "n", "q_min", "normalised_return", "pz_mm"])
        for code, name in ((1, "abort"), (2, "success")):
            for kk in (0, 1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 100):
                m = late & (outcome == code) & (k == kk)
                if m.any():
                    pz = float(data["observation"][torch.from_numpy(m), 0].mean()) * 28.5
                    w.writerow([name, kk, int(m.sum()), f"{q[m].mean():.4f}",
                                f"{ret[m].mean():.4f}", f"{pz:.2f}"])  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("checkpoints", nargs="+", type=Path)
    ap.add_argument("--tags", nargs="*")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    tags = args.tags or [p.stem for p in args.checkpoints]
    rows: list[dict] = []
    all_curves = {}
    for path, tag in zip(args.checkpoints, tags, strict=True):
        (args.out / f"{tag}-q_vz.csv").write_text("states,vz,q_min\n")
        all_curves[tag] = probe(path, args.out, tag, rows)
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(args.out / "summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, float) else v) for k, v in r.items()})
    from pegrl.report.figures import pyplot

    plt = pyplot()
    names = ["start", "free", "chamfer_contact", "bore"]
    fig, axes = plt.subplots(1, len(names), figsize=(4 * len(names), 3.2), sharex=True)
    vz = np.linspace(-1, 1, 41)
    for ax, name in zip(axes, names, strict=True):
        for tag, curves in all_curves.items():
            if name in curves:
                ax.plot(vz, curves[name] - curves[name].max(), label=tag)
        ax.axvline(-0.6, color="k", lw=0.5, ls=":")
        ax.set_title(name)
        ax.set_xlabel("vz (others at pi(s))")
    axes[0].set_ylabel("Q_min - max over vz")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out / "q_vz.png", dpi=110)
    # the actor's vz over a run's checkpoints (tags RUN-FRAMES), at the start state and in
    # chamfer contact, with the guide's, and the critic's slope there
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.2))
    for name, ax in zip(["start", "chamfer_contact"], axes, strict=True):
        runs: dict[str, list[dict]] = {}
        for r in rows:
            if r["states"] == name:
                runs.setdefault(r["checkpoint"].rsplit("-", 1)[0], []).append(r)
        for run, rs in runs.items():
            rs.sort(key=lambda r: r["frames"])
            f = [r["frames"] for r in rs]
            ax.plot(f, [r["pi_vz"] for r in rs], "o-", label=f"{run}: pi_vz")
            ax.plot(f, [r["guide_vz"] for r in rs], "k:", label=f"{run}: guide_vz")
            ax.plot(f, [10 * r["dQ_dvz"] for r in rs], "x--", label=f"{run}: 10 dQ/dvz")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_title(name)
        ax.set_xlabel("frames")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out / "pi_vz.png", dpi=110)


if __name__ == "__main__":
    main()
