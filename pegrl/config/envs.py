"""The recipe's `env` section (method §3): the TorchRL transforms between the composer task and
the agent.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pegrl.config.phases import NoiseConfig


@dataclass
class EnvConfig:
    """Observation/action processing chain (method §3)."""

    transforms: list[str] = field(
        default_factory=lambda: ["action_noise", "sensor_noise", "deadband", "scale"]
    )
    """Transforms applied, in this order, after the raw env. Names: deadband, sensor_noise,
    action_noise, scale (see pegrl.envs.chain.TRANSFORMS)."""
    deadband: float = 0.0005
    """Deadband half width a on px, py, m (method §3)."""
    position_noise: NoiseConfig = field(default_factory=NoiseConfig)
    """Noise on the position channels (m)."""
    force_noise: NoiseConfig = field(default_factory=NoiseConfig)
    """Noise on the force channels Fx, Fy, Fz, N."""
    torque_noise: NoiseConfig = field(default_factory=NoiseConfig)
    """Noise on the torque channels Tx, Ty (about the peg tip), N m. A recipe or a run's
    config.yaml written before forces and torques were separated names one group,
    `env.ft_noise`: it still loads, its values applied to both groups (with a warning)."""
    action_noise: NoiseConfig = field(default_factory=NoiseConfig)
    """Noise on the commanded action (normalised units, kept in [-1, 1])."""
    tare: bool = False
    """Zero the F/T channels at every reset, as a cell zeroes its sensor in free space
    before an insertion: the reset observation's forces and torques are subtracted from
    every observation of the episode (`pegrl.envs.transforms.SensorTare`, after the sensor
    noise, before the scale). The exported controller does not tare: the cell does."""
    history: int = 1
    """Observation history: the policy sees the last `history` processed observations
    stacked along the channels, oldest first and the current frame last (TorchRL's
    `CatFrames` at the end of the chain, after the scale; at reset the stack is the first
    frame repeated). 1 = the memoryless observation of method §2; 1 to 16. The networks
    take `history` x channels inputs, the guide acts on the current frame only, and
    pretraining shows the networks a still history (the drawn state repeated, as at
    reset). Not exportable above 1."""
