"""The one config loader (TOML tables onto frozen dataclass trees); see schemas/_config.py."""
from ._config import ConfigError, check_at_least, check_non_negative, merge_table, read_toml, to_table

__all__ = ["ConfigError", "check_at_least", "check_non_negative", "merge_table", "read_toml", "to_table"]
