"""Does the student know the friction when it reaches the bore entry? (docs/journal/,
"Training the episode's first steps"). Episodes with the friction drawn per episode from
the training range (every other randomised factor off, the nominal start rule), seeds
600000+i; each is played by the student until the tip first reaches 26.5 mm (the entry),
and what it holds there is kept: its GRU output (`memory`), and the observations it has
seen (the last 16, flattened). A ridge regression fitted on the first half of the
episodes predicts, on the second half, the friction and whether it is at or below the
privileged teacher's threshold; the prior (the training half's majority class, its mean
friction) is the baseline; a small MLP beside it is the nonlinear read. The same again
where the tip first reaches 25.5 and 24.5 mm, inside the entry (an episode that ends above
a height counts where it ended).

    python investigations/privileged-teacher/probe.py \
        results/robust/insert-privileged-s1/policy 200 [key=value ...]
"""

import sys
from dataclasses import fields

import numpy as np
import torch
from torchrl.envs.utils import ExplorationType, set_exploration_type, step_mdp

from pegrl.config import RandomizeConfig
from pegrl.envs.composer_env import FRICTION_KEY
from pegrl.policies.sources import load_policy

FACTORS = tuple(f.name for f in fields(RandomizeConfig) if f.name != "friction")
SEED = 600000
HEIGHTS = (0.0265, 0.0255, 0.0245)  # m: where the chamfer meets the bore, then in the entry

src, episodes, extra = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
overrides = [f"sim.randomize.{f}=null" for f in FACTORS] + extra
student = load_policy(src, "insert").with_overrides(overrides)
# the teacher's threshold and the student's acting window, as its recipe has them
THRESHOLD = float(student.recipe.insert.guide.low_friction_below)
WINDOW = int(student.recipe.train.network.memory_window)
env = student.make_env(seed=SEED)
memory = {h: [] for h in HEIGHTS}
seen = {h: [] for h in HEIGHTS}
steps = {h: [] for h in HEIGHTS}
friction = []


def keep(h: float, t: int, td, history: list) -> None:
    """What the student holds at step t, where the tip first reached height h."""
    rows = torch.stack(history[-WINDOW:])
    rows = torch.cat([rows.new_zeros(WINDOW - len(rows), rows.shape[-1]), rows])
    memory[h].append(td["memory"].numpy())
    seen[h].append(rows.flatten().numpy())
    steps[h].append(t)


with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
    for i in range(episodes):
        env.set_seed(SEED + i)
        td = env.reset()
        history, pending = [], list(HEIGHTS)
        for t in range(450):
            td = student.module(td)
            history.append(td["observation"])
            while pending and float(td["position"][2]) <= pending[0]:
                keep(pending.pop(0), t, td, history)
            if not pending:
                break
            td = env.step(td)
            if bool(td["next", "done"]):
                break
            td = step_mdp(td)
        for h in pending:
            keep(h, t, td, history)
        friction.append(float(td[FRICTION_KEY]))
friction_a = np.array(friction)
low = friction_a <= THRESHOLD
half = episodes // 2


def ridge(x: np.ndarray, y: np.ndarray, lam: float = 1e-2) -> np.ndarray:
    """Predictions on the second half of a ridge regression fitted on the first (features
    standardised and the target centred on the first half, so the penalty shrinks towards
    the prior mean)."""
    mu, sd, y0 = x[:half].mean(0), x[:half].std(0) + 1e-8, y[:half].mean()
    z = (x - mu) / sd
    a = z[:half]
    w = np.linalg.solve(a.T @ a + lam * half * np.eye(a.shape[1]), a.T @ (y[:half] - y0))
    return y0 + z[half:] @ w


def mlp(x: np.ndarray, y: np.ndarray, decay: float) -> np.ndarray:
    """The nonlinear read: a 64-64 ReLU MLP regressing y (standardised inputs, Adam, 2000
    full-batch steps, weight decay `decay`, seeded), fitted on the first half; its
    predictions on the second."""
    torch.manual_seed(0)
    mu, sd, y0 = x[:half].mean(0), x[:half].std(0) + 1e-8, y[:half].mean()
    z = torch.as_tensor((x - mu) / sd, dtype=torch.float32)
    target = torch.as_tensor(y[:half] - y0, dtype=torch.float32)
    net = torch.nn.Sequential(
        torch.nn.Linear(z.shape[1], 64), torch.nn.ReLU(), torch.nn.Linear(64, 64),
        torch.nn.ReLU(), torch.nn.Linear(64, 1),
    )  # fmt: skip
    opt = torch.optim.AdamW(net.parameters(), lr=1e-3, weight_decay=decay)
    for _ in range(2000):
        opt.zero_grad()
        loss = ((net(z[:half]).squeeze(-1) - target) ** 2).mean()
        loss.backward()
        opt.step()
    with torch.no_grad():
        return y0 + net(z[half:]).squeeze(-1).numpy()


test_low, test_f = low[half:], friction_a[half:]
prior_acc = max(test_low.mean(), 1 - test_low.mean())
prior_rmse = np.sqrt(np.mean((test_f - friction_a[:half].mean()) ** 2))
print(
    f"{src}: {episodes} episodes, friction in [{friction_a.min():.2f}, {friction_a.max():.2f}], "
    f"{low.mean():.0%} at or below {THRESHOLD}"
)
print(f"  prior: low-friction accuracy {prior_acc:.2f}, friction RMSE {prior_rmse:.3f}")
for h in HEIGHTS:
    print(f"  at {h * 1000:.1f} mm (step {np.mean(steps[h]):.1f} on average):")
    for name, x in (("GRU memory", memory[h]), ("last 16 observations", seen[h])):
        x = np.array(x)
        for lam in (1e-2, 1.0, 100.0):  # the ridge penalty per sample, standardised features
            acc = np.mean((ridge(x, low.astype(float), lam) > 0.5) == test_low)
            rmse = np.sqrt(np.mean((ridge(x, friction_a, lam) - test_f) ** 2))
            print(f"    {name}, ridge {lam:g}: accuracy {acc:.2f}, friction RMSE {rmse:.3f}")
        for decay in (1e-2, 1.0):
            acc = np.mean((mlp(x, low.astype(float), decay) > 0.5) == test_low)
            rmse = np.sqrt(np.mean((mlp(x, friction_a, decay) - test_f) ** 2))
            print(f"    {name}, MLP decay {decay:g}: accuracy {acc:.2f}, friction RMSE {rmse:.3f}")
