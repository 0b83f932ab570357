"""The wrench in the rim law's bore entry, per condition (docs/journal/, "A
force-limited entry"): can the axial force tell a peg that slides in from one that wedges?

The rim-law guide of recipes/history/insert-memory.yaml with the command line's overrides,
randomisation off, episodes from the screening seeds 600000+i. Per condition: successes,
mean steps, and in the entry band (26.5 -> 24.5 mm) the steps, the step-mean Fz (mean,
max) and |T| (mean, max); then a line per failed episode.

    python investigations/entry-wrench/wrench.py 10 insert.guide.rim.entry_descent=-0.03 \
        insert.guide.rim.entry_force_gain=0.003
"""

import sys
from dataclasses import fields

import numpy as np

from pegrl.config import RandomizeConfig
from pegrl.evaluation.episodes import rollout_episode
from pegrl.policies.sources import load_guide

FACTORS = tuple(f.name for f in fields(RandomizeConfig))  # every per-episode draw, off
SEED = 600000
ENTRY = (0.0245, 0.0265)  # the entry band, tip height, m
CONDITIONS = {
    "nominal": [],
    "friction 0.3": ["sim.contact.friction=0.3"],
    "tilt 3 deg": ["insert.start_tilt_deg=3.0"],
    "clearance 0.0125 mm": ["sim.geometry.hole_diameter=0.024975"],
}

episodes, extra = int(sys.argv[1]), sys.argv[2:]
for name, condition in CONDITIONS.items():
    overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + extra + condition
    policy = load_guide("insert", "recipes/history/insert-memory.yaml").with_overrides(overrides)
    env = policy.make_env(seed=SEED)
    # the recipe's ObservationScale (pz, Fx, Fy, Fz, Tx, Ty): back to m, N, N m
    scale = next(t for t in env.transform if hasattr(t, "scales")).scales.numpy()
    rows = []
    for i in range(episodes):
        td = rollout_episode(env, policy.module, SEED + i, 450)
        obs = td["observation"].numpy() / scale
        pz, fz, torque = obs[:, 0], obs[:, 3], np.hypot(obs[:, 4], obs[:, 5])
        band = (pz > ENTRY[0]) & (pz <= ENTRY[1])
        fz_b, t_b = (fz[band], torque[band]) if band.any() else (np.full(1, np.nan),) * 2
        success = bool(td["next", "success"][-1].any())
        rows.append((success, len(pz), band.sum(), fz_b.mean(), fz_b.max(), t_b.mean(), t_b.max()))
    r = np.array(rows, dtype=float)
    print(
        f"{name}: {int(r[:, 0].sum())}/{episodes} inserted, {r[:, 1].mean():.1f} steps; "
        f"entry band {r[:, 2].mean():.1f} steps, Fz mean {np.nanmean(r[:, 3]):.2f} "
        f"max {np.nanmax(r[:, 4]):.2f} N, |T| mean {np.nanmean(r[:, 5]):.4f} "
        f"max {np.nanmax(r[:, 6]):.4f} N m"
    )
    for row in r[r[:, 0] == 0]:
        print(
            f"  failed: {row[1]:.0f} steps, {row[2]:.0f} in the entry, "
            f"Fz mean {row[3]:.2f} max {row[4]:.2f} N"
        )
    env.close()
