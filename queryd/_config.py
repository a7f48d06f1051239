"""queryd's config section: `[query]` of a TOML file onto `EngineConfig` (the one loader, `schemas.config`).

    [query]
    keyframes_per_object = 3
    robot = "ground"
    robot_radius_m = 0.25
    [query.match]            # the text step (mapper.vocab.MatchConfig)
    accept_score = 0.60

`queryd serve MAP --query-config FILE.toml`; the `--robot` / `--robot-radius` flags override the file.
"""
from __future__ import annotations

from pathlib import Path

from schemas.config import ConfigError, merge_table, read_toml

from ._engine import EngineConfig


def load_engine_config(path: str | Path | None, *, base: EngineConfig | None = None) -> EngineConfig:
    """`base` (default EngineConfig()) with the file's `[query]` table merged over it; other tables are refused."""
    config = base or EngineConfig()
    if path is None:
        return config
    data = read_toml(path)
    unknown = sorted(set(data) - {"query"})
    if unknown:
        raise ConfigError(f"{path}: {unknown[0]}", "unknown table (queryd reads only [query])")
    return merge_table(config, data.get("query", {}), source=str(path), table_name="query")
