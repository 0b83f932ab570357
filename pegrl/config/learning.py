"""The recipe's `train` section (method §6): networks, the TD3 loss, prioritised replay, the
guided collector, the epsilon schedule, pretraining, logging, evaluation and selection.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class NetworkConfig:
    actor_hidden: list[int] = field(default_factory=lambda: [256, 256])
    """Hidden layer widths of the actor MLP."""
    critic_hidden: list[int] = field(default_factory=lambda: [256, 256])
    """Hidden layer widths of each critic MLP."""
    critic_tanh: bool = False
    """Squash the critic output with tanh (only with loss.normalized_return; the plain-TD3
    ablation is never squashed). Off by default: abort targets are exactly -1, where tanh
    saturates (see pegrl.agents.networks.make_critic)."""
    memory: str = "none"
    """none | gru. gru: the actor and each critic read the observation history through
    a GRU of `memory_hidden` units (TorchRL's GRUModule when acting; trained on trajectory
    slices of `train.replay.slice_len` steps, pegrl.agents.memory). Not with
    `env.history > 1` (one memory at a time)."""
    memory_hidden: int = 32
    """Hidden units of each GRU (`memory: gru`). 32: with 64 the GRUs' backward over the
    slices dominates the update (6 updates/s beside another training, against about 8
    with 32; docs/journal/, "Memory: a recurrent policy")."""
    memory_window: int = 0
    """How far back the acting GRU actor reads (`memory: gru`). 0: its state is carried
    over the whole episode (TorchRL's GRUModule, one step at a time). K >= 1: at every step
    the GRU re-reads the episode's last K observations from a zero state, the horizon the
    learner trains it on (slices of `train.replay.slice_len` steps from zero); at most
    slice_len. Why: a state carried for hundreds of steps is one the learner never saw,
    and it can drift (docs/journal/, "Acting on the trained horizon"). An acting
    setting, not a weight: a trained recurrent policy may be evaluated with another."""

    critic_privileged: bool = False
    """An asymmetric actor-critic (Pinto et al. 2018, "Asymmetric actor critic for
    image-based robot learning"): the critics read cat(observation, privileged), the scene
    state the simulator knows and no sensor gives (true tip position and tilt, true contact
    force, friction, clearance; pegrl.envs.privileged), while the actor still reads the
    observation alone and stays deployable. Why: the critic that rates the teacher's action
    against the actor's (`train.loss.guide_bc_filter`) can then tell the scenes where the
    teacher fails from those where it succeeds, which pz and F/T alone blur."""
    equivariant: bool = False
    """The actor averaged over the half turn about the hole's axis: pi(s) = (f(s) + M_a
    f(M_s s)) / 2, M the sign flip of every lateral (x, y) component (pegrl.agents.symmetry.
    HalfTurn), so that pi(M_s s) = M_a pi(s) exactly and, where the observation is the
    same after the half turn (before any contact), the lateral action is 0. Why: the
    plain actor moves its first steps one way whatever the offset (docs/journal/, "The
    lateral drift"). A recurrent actor needs `memory_window` >= 1. The critics are
    unchanged; the exported controller averages the same way."""

    @property
    def recurrent(self) -> bool:
        """Whether the networks carry a memory (`memory` is not none): the one test the
        replay, the learner, the transforms and the loop make."""
        return self.memory != "none"


@dataclass
class LossConfig:
    gamma: float = 0.99
    """Discount."""
    normalized_return: bool = True
    """Use the normalised target y = (r + g Q') / (1 + g) (eq. 13); false = plain TD3."""
    normalized_gamma: float = 99.0
    """g of eq. 13. The normalised target is y = (1 - b) r + b Q' with b = g / (1 + g), its
    effective discount; Q stays in (-1, 1) for any g >= 0. With g = gamma = 0.99, b is
    about 0.5: a horizon of two 5 ms steps, too short to see an abort coming (measured:
    the actor then drifts to a withdrawing action within ~1,000 updates). g = 99 gives
    b = 0.99, the plain target's horizon."""
    policy_noise: float = 0.2
    """Target policy smoothing std sigma (eq. 19)."""
    noise_clip: float = 0.5
    """Target policy smoothing clip c (eq. 19)."""
    tau: float = 0.005
    """Soft target update rate (eq. 16)."""
    policy_delay: int = 2
    """Actor (and target) update every this many critic updates."""
    actor_warmup_updates: int = 2000
    """Critic-only updates before the first actor step. The pretrained critic regresses
    immediate rewards (method §6), which do not depend on the action, so its action gradient
    is noise until it has fitted real transitions; an actor step before that undoes the
    actor's pretraining (measured: a pretrained actor completing 10/10 fell to 0/10)."""
    guide_bc: bool = True
    """TD3+BC actor loss (Fujimoto & Gu 2021) with the guide as the behaviour anchor:
    -alpha Q(s, pi(s)) / mean|Q| + |pi(s) - guide(s)|^2. At a 5 ms step one action changes
    the next state by a fraction of a millimetre, so the critic's action gradient is
    mostly approximation noise, and Adam follows noise at full step size: with the pure
    TD3 actor loss a pretrained actor completing 10/10 drifted to a saturated withdrawing
    action within ~1,000 actor steps (docs/results.md). False = the paper's actor loss."""
    guide_bc_descent_weight: float = 1.0
    """Weight of the descent axis vz (action 2 in both phases) in the TD3+BC anchor
    sum_i w_i (pi_i(s) - guide_i(s))^2; the other axes weigh 1. The anchor pulls with
    2 w (pi - guide) against the Q term's alpha dQ/da / mean|Q|, and at a 5 ms step dQ/dvz
    is about 0.01 per unit action (docs/results.md): with w = 1 the actor stays within
    ~0.02 of the guide's descent, with w = 0.02 the critic can speed it up while the
    guide's compliance (vx, vy, wx, wy) stays anchored."""
    guide_bc_slower_weight: float | None = None
    """Weight of vz in the TD3+BC anchor where the actor descends slower than the guide
    (pi_vz(s) > guide_vz(s): a slower descent, a stop or a withdrawal); where it descends
    faster, `guide_bc_descent_weight` holds. None = `guide_bc_descent_weight` both ways.
    The loose vz weight exists to let the critic speed the descent up; both ways it also
    lets noise-level Q slopes (~0.01 per unit vz at a 5 ms step) turn the descent around,
    and once tanh saturates at vz = +1 no gradient brings it back (measured on the
    randomised recipe: HEIGHT aborts from ~8,000 frames on; docs/journal/, "Why the
    robust recipe collapsed"). 1 anchors the slower side like the other axes."""
    guide_bc_alpha: float = 1.0
    """alpha of the TD3+BC actor loss, the weight of the normalised Q term (their default
    2.5 let the actor collapse once, after ~15k updates at batch 1024; docs/results.md)."""
    guide_bc_filter: str = "none"
    """Where the TD3+BC anchor acts: `none` (on every sample) or `q` (the Q-filter of Nair
    et al. 2018, "Overcoming exploration in reinforcement learning with demonstrations",
    eq. 7: only on the samples where the first critic rates the teacher's action above the
    actor's, Q1(s, guide(s)) > Q1(s, pi(s))). With `q` the actor follows the teacher where
    the critic says the teacher is right and is free of it where the critic has learned
    better (method §6); the share of samples kept is logged as `train/anchor_kept`."""
    guide_bc_schedule: str = "constant"
    """Weight of the TD3+BC anchor over training: `constant` (1, always) or `epsilon` (the
    annealer's current epsilon over `train.guidance.epsilon`, so that the anchor halves each
    time the annealing test halves epsilon and the actor may leave the guide where the
    guide fails; needs `train.guidance.epsilon` > 0). It acts only where epsilon is halved:
    at Algorithm 3's test every 100 episodes a 36,000-frame run tests once or twice and never
    halves. Measured with tests every 20 episodes (docs/journal/, "The paper's
    annealing, made to fire", two seeds): the teacher's speed, peaks on the grid the
    same or lower, and no gain where the teacher fails."""
    actor_lr: float = 1e-4
    """Adam learning rate of the actor."""
    critic_lr: float = 3e-4
    """Adam learning rate of the twin critics."""
    loss_function: str = "smooth_l1"
    """Critic regression loss passed to TorchRL's TD3Loss: l1 | l2 | smooth_l1."""


@dataclass
class ReplayConfig:
    capacity: int = 1_000_000
    """FIFO capacity (method §6)."""
    batch_size: int = 1024
    """Transitions per TD3 update."""
    prioritized: bool = True
    """TorchRL prioritised replay (priority = TD error); false = uniform."""
    alpha: float = 0.6
    """Prioritisation exponent (0 = uniform; Schaul et al. 2016)."""
    beta: float = 0.4
    """Importance-sampling exponent of the prioritised sampler."""
    slice_len: int = 16
    """`train.network.memory: gru`: steps of one trajectory per sampled slice (TorchRL's
    SliceSampler); batch_size is then slices x slice_len rows. Unused without memory."""
    burn_in: int = 8
    """`train.network.memory: gru`: the first steps of each slice only warm the GRUs up
    from zero (R2D2's burn-in); the losses use the other slice_len - burn_in. A state
    younger than burn_in + 1 steps is then in no loss, and the actor acts from such states
    in every episode's first burn_in steps (a window or a carried state starts from zero
    at reset): 0 trains every age from 1 to slice_len (docs/journal/, "Training the
    episode's first steps")."""
    mirror: bool = False
    """Replay every sampled slice through one of the scene's four mirror symmetries
    (identity, x -> -x, y -> -y, both: the half turn about the hole's axis), drawn per slice
    from the recipe's seed: observations, next observations and actions sign-flipped as
    polar and axial vectors, rewards unchanged (`pegrl.agents.symmetry`; docs/method.md,
    "a learner free to leave its teacher"). Not with `network.critic_privileged`."""


@dataclass
class CollectorConfig:
    total_frames: int = 60_000
    """Environment steps to collect in total."""
    frames_per_batch: int = 450
    """Steps per collector batch."""
    init_random_frames: int = 2_000
    """Steps collected before the first update."""
    updates_per_batch: int = 0
    """Gradient updates per batch; 0 = as many as frames in the batch (UTD 1)."""
    exploration_std: float = 0.1
    """Std of the Gaussian exploration noise added to the actor's action."""
    sync: bool = False
    """True: collect and learn in one thread (exactly reproducible); false: concurrent."""
    workers: int = 1
    """Collector workers, each with its own environment and its own seeds (method §6,
    guided exploration in every worker). 1: one environment in the trainer's process (the
    reproducible reference path); more: TorchRL's multi-process (backend local) or Ray
    (backend ray) collector gathering frames_per_batch / workers steps from each worker per
    batch, so frames_per_batch must be a multiple of workers (docs/scaling.md)."""
    backend: str = "local"
    """Where the collector workers run: local (processes on this machine) | ray (Ray actors:
    TorchRL's RayCollector, on a cluster or a local Ray instance; pip install 'pegrl[ray]')."""
    ray_address: str | None = None
    """Ray cluster to join with backend ray (ray.init(address=...)); None: the RAY_ADDRESS
    environment variable if set, else a Ray instance started on this machine."""


@dataclass
class GuidanceConfig:
    """Guided exploration with adaptive annealing (method §6, Algorithm 3)."""

    epsilon: float = 0.5
    """Initial probability of taking the guide's action (0 disables guidance)."""
    threshold: int = 5
    """Initial completion threshold N."""
    test_every_episodes: int = 100
    """Run a test every this many training episodes."""
    test_episodes: int = 10
    """Deterministic test episodes per test."""
    passes_to_halve: int = 3
    """Consecutive passes that halve epsilon (and raise N by one)."""
    finetune_frames: int = 0
    """The run's last this many frames are a fine-tuning stage: epsilon and the TD3+BC
    anchor's weight are 0 there, so the guide neither acts nor anchors and only the reward
    drives the actor (method §6: what the teacher taught is where the stage starts, not a
    bound on where it ends). 0: no such stage."""
    converged_tests: int = 0
    """Stop the run before total_frames once this many consecutive tests in a row each
    completed every test episode, and the run has at least `converged_min_frames` frames
    (docs/method.md, "a budget that stops when the tests pass"). 0: run to total_frames."""
    converged_min_frames: int = 0
    """No convergence stop before this many frames."""


@dataclass
class PretrainConfig:
    """Pretraining on guide data (method §6)."""

    actor: bool = True
    """Regress the actor on guide actions over uniformly drawn states."""
    critic: bool = True
    """Regress the critics on immediate rewards (gamma = 0)."""
    samples: int = 50_000
    """Uniformly drawn states (and actions) per data set."""
    steps: int = 2_000
    """Gradient steps per network."""
    batch_size: int = 256
    """Minibatch size of the pretraining regressions."""
    lr: float = 1e-3
    """Adam learning rate of the pretraining regressions."""
    done_reward: float = 0.7
    """Reward target at done states (method §6)."""
    insert_z_margin: float = 0.001
    """Insert pretraining draws pz from success_z - this up to limit_z, so that a few drawn
    states lie past the goal and count as done, m."""
    threads: int = 1
    """torch intra-op threads while pretraining (set by the trainer for this stage). One:
    on a shared 2-core machine two threads made a step 16x slower on average
    (docs/results.md, `pegrl bench threads`)."""


@dataclass
class LoggerConfig:
    backend: str = "wandb"
    """wandb | tensorboard | csv | none. wandb runs offline unless WANDB_MODE=online;
    tensorboard writes RUN/tensorboard/ (TorchRL's TensorboardLogger)."""
    project: str = "pegrl"
    """wandb project name."""
    log_every: int = 1
    """Log every this many collector batches."""


@dataclass
class EvalConfig:
    episodes: int = 100
    """Episodes of the final evaluation."""
    seed: int = 10_000
    """Seed of the final evaluation (fresh seeds, distinct from training)."""
    threads: int = 1
    """torch intra-op threads for evaluation episodes (the annealing tests and the final
    evaluation): one, the actor's batch-1 inference gains nothing from a second
    (docs/results.md, `pegrl bench threads`)."""


@dataclass
class SelectionConfig:
    """Which actor a run keeps: the last one, or the best tested one (docs/method.md, "Where
    pegrl departs from the paper").

    A run's tested completion rate can swing between 0.0 and 1.0 within a few batches
    (docs/journal/, "Why seed 0 differs"), so the last actor is one draw of a bimodal
    outcome. With `every_frames > 0` the run tests the deterministic actor on one fixed set
    of start states every `every_frames` frames (and once more at the end) and keeps the
    best; these tests feed nothing back into training (the annealer has its own)."""

    every_frames: int = 0
    """Frames between selection tests; 0 = off: the run keeps its last actor (the paper's
    method)."""
    episodes: int = 20
    """Episodes of each selection test, the same start states every time."""
    seed: int = 20_000
    """First episode seed of the selection tests (episodes seed .. seed + episodes - 1;
    distinct from train.eval.seed and from the annealing tests' derived seeds)."""


@dataclass
class CurriculumConfig:
    """A scene curriculum (pegrl.sim.curriculum): the ranged `sim.randomize` fields drawn
    more often where the training episodes fail."""

    bins: int = 0
    """Bins per ranged field (the ends of each range are bins of their own). 0: off, every
    field uniform over its range. Needs one local collector worker (the curriculum is
    shared in-process with the collector's env); a recipe without ranged fields has
    nothing for it to weigh."""
    mix: float = 0.5
    """The share of each field's draws that stays uniform over its bins, so that no scene
    of the range is forgotten; the rest follows the bins' smoothed failure rates."""
    parts: bool = False
    """Draw the family's part (`sim.parts`) by the parts' smoothed failure rates, each part
    a bin, `mix` of the draws uniform (docs/turning.md, "A part curriculum"). Off: every
    part equally often. Needs one local collector worker; a recipe without a family of two
    parts or more (one part played) has nothing for it to weigh. Independent of `bins` (0
    keeps the scene fields uniform)."""


@dataclass
class TrainConfig:
    network: NetworkConfig = field(default_factory=NetworkConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    replay: ReplayConfig = field(default_factory=ReplayConfig)
    collector: CollectorConfig = field(default_factory=CollectorConfig)
    guidance: GuidanceConfig = field(default_factory=GuidanceConfig)
    pretrain: PretrainConfig = field(default_factory=PretrainConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    selection: SelectionConfig = field(default_factory=SelectionConfig)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    checkpoint_every: int = 20
    """Checkpoint every this many collector batches."""
    threads: int = 1
    """torch intra-op threads of the learner (TD3 updates; pretraining and evaluation have
    their own: train.pretrain.threads, train.eval.threads). One: on 2 cores a second
    thread makes a lone update 1.5x faster on an idle machine but 7-26x slower while
    another process holds a core, and beside training's collector thread it is 1.1-1.2x
    slower (docs/results.md, `pegrl bench threads`)."""
    device: str = "auto"
    """Device of the learner: its networks, target networks, optimisers and the replay
    buffer's storage. auto | cpu | cuda (auto: cuda when torch.cuda.is_available()).
    Pretraining, collection and evaluation stay on the CPU with MuJoCo; the collector's
    and the tests' copies of the actor take the learner's weights across devices."""
    cuda_graph: bool = False
    """Capture the TD3 update in CUDA graphs (TensorDict's CudaGraphModule): fewer kernel
    launches per update on a GPU. Needs the learner on cuda."""
    compile: bool = False
    """torch.compile the TD3 update's critic and actor losses, forward and backward
    (TorchInductor; some 30 s of compilation at the first updates). Not bit-identical to the eager
    update (fused kernels round differently, the smoothing noise comes from Inductor's
    generator), so off by default; measured in docs/results.md, "Learner speed". Not
    with train.cuda_graph."""
