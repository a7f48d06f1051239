"""The one config loader: every table of every config goes through schemas.config.merge_table."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import pytest

from schemas import UserInputError, exit_code
from schemas.config import ConfigError, check_non_negative, merge_table, read_toml, to_table


@dataclass(frozen=True)
class Inner:
    radius_m: float = 0.15
    mode: Literal["fast", "slow"] = "fast"
    names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        check_non_negative(self)


@dataclass(frozen=True)
class Outer:
    steps: int = 3
    enabled: bool = True
    model: str | None = None
    inner: Inner = field(default_factory=Inner)


def test_merge_applies_nested_tables_and_coerces_ints_to_floats():
    cfg = merge_table(Outer(), {"steps": 5, "inner": {"radius_m": 1, "names": ["a", "b"], "mode": "slow"}},
                      source="f.toml")
    assert cfg == Outer(steps=5, inner=Inner(radius_m=1.0, mode="slow", names=("a", "b")))
    assert isinstance(cfg.inner.radius_m, float)
    assert merge_table(cfg, {}, source="f.toml") is cfg
    assert to_table(cfg) == {"steps": 5, "enabled": True, "model": None,
                             "inner": {"radius_m": 1.0, "mode": "slow", "names": ["a", "b"]}}


@pytest.mark.parametrize("table, where, problem", [
    ({"stepz": 1}, r"f.toml: stepz", "unknown key .known: steps, enabled, model, inner"),
    ({"steps": "many"}, r"f.toml: steps", "expected an integer"),
    ({"steps": True}, r"f.toml: steps", "expected an integer"),
    ({"enabled": 1}, r"f.toml: enabled", "expected true/false"),
    ({"model": 3}, r"f.toml: model", "expected a string"),
    ({"inner": 3}, r"f.toml: \[inner\]", "must be a table"),
    ({"inner": {"mode": "medium"}}, r"f.toml: \[inner\] mode", "expected one of 'fast', 'slow'"),
    ({"inner": {"names": "a"}}, r"f.toml: \[inner\] names", "expected a list"),
    ({"inner": {"names": ["a", 2]}}, r"f.toml: \[inner\] names\[1\]", "expected a string"),
    ({"inner": {"radius_m": -1}}, r"f.toml: \[inner\]", "radius_m must be >= 0"),
])
def test_a_bad_key_or_value_names_the_file_table_and_key(table, where, problem):
    with pytest.raises(ConfigError, match=f"^config {where}: {problem}") as info:
        merge_table(Outer(), table, source="f.toml")
    assert isinstance(info.value, UserInputError) and exit_code(info.value) == 2


def test_read_toml_refuses_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="missing.toml: file not found"):
        read_toml(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[tracking\n")
    with pytest.raises(ConfigError, match="bad.toml: not valid TOML"):
        read_toml(bad)
    with pytest.raises(ConfigError, match="is a directory"):
        read_toml(tmp_path)


def test_the_build_tree_loads_once_and_names_the_stage(tmp_path):
    from mapper import load_build_config

    f = tmp_path / "build.toml"
    f.write_text("[tracking]\niterations = 7\n[fuse]\nvoxel_m = 0.05\n[segment]\nmin_pixels = 9\n")
    cfg = load_build_config("accurate", f)
    assert cfg.slam.preset == "accurate" and cfg.slam.tracking.iterations == 7
    assert cfg.fuse.voxel_m == 0.05 and cfg.segment == {"min_pixels": 9} and cfg.base_dir == tmp_path
    table = cfg.to_table()
    assert table["slam"]["tracking"]["iterations"] == 7 and table["fuse"]["voxel_m"] == 0.05
    f.write_text("[fuse]\nvoxel_size = 0.1\n")
    with pytest.raises(ConfigError, match=r"build.toml: \[fuse\] voxel_size: unknown key"):
        load_build_config("fast", f)
    f.write_text("[mapping]\nssim_weight = 2.0\n")
    with pytest.raises(ConfigError, match=r"build.toml: \[mapping\]: ssim_weight must be in \[0, 1\]"):
        load_build_config("fast", f)


def test_queryd_reads_its_own_table(tmp_path):
    from queryd._config import load_engine_config

    f = tmp_path / "q.toml"
    f.write_text('[query]\nrobot = "ground"\nkeyframes_per_object = 2\n')
    cfg = load_engine_config(f)
    from mapper.vocab import MatchConfig

    assert cfg.robot == "ground" and cfg.keyframes_per_object == 2 and cfg.match == MatchConfig()
    f.write_text('[query.match]\naccept_score = 0.7\n')
    assert load_engine_config(f).match.accept_score == 0.7
    f.write_text('[query]\nrobot = "boat"\n')
    with pytest.raises(ConfigError, match=r"q.toml: \[query\] robot: expected one of 'aerial', 'ground'"):
        load_engine_config(f)
    f.write_text('[tracking]\niterations = 3\n')
    with pytest.raises(ConfigError, match="q.toml: tracking: unknown table"):
        load_engine_config(f)
