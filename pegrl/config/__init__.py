"""Typed recipes: the schema (`schema`), its checks (`validation`) and the one API that
loads, overrides, builds and saves them (`recipes`).

    cfg = load_recipe("recipes/insert.yaml", ["train.replay.batch_size=256"])
    cfg = with_overrides(cfg, {"sim.contact.friction": 0.2})
"""

from pegrl.config.envs import EnvConfig
from pegrl.config.learning import (
    CollectorConfig,
    CurriculumConfig,
    EvalConfig,
    GuidanceConfig,
    LoggerConfig,
    LossConfig,
    NetworkConfig,
    PretrainConfig,
    ReplayConfig,
    SelectionConfig,
    TrainConfig,
)
from pegrl.config.phases import (
    InsertConfig,
    InsertGuideConfig,
    NoiseConfig,
    RewardConfig,
    RimGuideConfig,
    SearchConfig,
    SearchGuideConfig,
)
from pegrl.config.recipes import (
    RecipeLike,
    for_phase,
    load_recipe,
    normalise_override,
    override_keys,
    parse_overrides,
    recipe_from_dict,
    resolve_recipe,
    save_recipe,
    to_dict,
    with_overrides,
)
from pegrl.config.schema import PHASES, RecipeConfig, check_phase, deg
from pegrl.config.sim import (
    ArmConfig,
    ContactConfig,
    ControlConfig,
    GeometryConfig,
    HolderConfig,
    PhysicsConfig,
    RandomizeConfig,
    SimConfig,
)
from pegrl.config.validation import LOGGER_BACKENDS, require_extras, validate

__all__ = [
    "PHASES",
    "LOGGER_BACKENDS",
    "ArmConfig",
    "CollectorConfig",
    "ContactConfig",
    "CurriculumConfig",
    "ControlConfig",
    "EnvConfig",
    "EvalConfig",
    "SelectionConfig",
    "GeometryConfig",
    "GuidanceConfig",
    "HolderConfig",
    "InsertConfig",
    "InsertGuideConfig",
    "LoggerConfig",
    "LossConfig",
    "NetworkConfig",
    "NoiseConfig",
    "PhysicsConfig",
    "PretrainConfig",
    "RandomizeConfig",
    "RecipeConfig",
    "RecipeLike",
    "ReplayConfig",
    "RewardConfig",
    "RimGuideConfig",
    "SearchConfig",
    "SearchGuideConfig",
    "SimConfig",
    "TrainConfig",
    "check_phase",
    "deg",
    "for_phase",
    "load_recipe",
    "normalise_override",
    "override_keys",
    "require_extras",
    "parse_overrides",
    "recipe_from_dict",
    "resolve_recipe",
    "save_recipe",
    "to_dict",
    "validate",
    "with_overrides",
]
