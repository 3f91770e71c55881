"""The workflow's config: read and validated against its schema, a bad key or station in one line with a hint.

:func:`config_problem` turns the first schema error of a config into one line naming the key path (an
unknown key with the nearest allowed one: ``scenario`` -> did you mean 'scenarios'?), instead of the
schema validator's dump of the whole schema; :func:`station_problem` names a station the stations folder
does not have, with the nearest one it has. ``common.smk`` runs both before anything else; a job run by
hand reads the config with :func:`read_config`.
"""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from ..messages import did_you_mean, schema_problem
from ..station.schema import station_path

CONFIG_SCHEMA = Path(__file__).resolve().parents[2] / "schemas" / "config.schema.yaml"


def _schema() -> dict:
    with open(CONFIG_SCHEMA) as f:
        return yaml.safe_load(f)


def config_problem(cfg: dict) -> str | None:
    """The first schema error of a config as one line (key path, reason, hint), or None."""
    import jsonschema

    v = jsonschema.Draft202012Validator(_schema())
    errors = sorted(v.iter_errors(cfg), key=lambda e: (len(e.path), list(map(str, e.path))))
    if not errors:
        return None
    field, reason, hint = schema_problem(errors[0])
    return f"{field or '(top level)'}: {reason}" + (f" ({hint})" if hint else "")


def station_problem(cfg: dict) -> str | None:
    """A station of ``stations`` (or of ``compare``) that the stations folder does not have, as one line with the
    nearest name."""
    folder = Path(cfg.get("stations_dir", "stations"))
    named = [(f"stations[{i}]", name) for i, name in enumerate(cfg.get("stations") or [])]
    named += [(f"compare[{i}].station", c["station"]) for i, c in enumerate(cfg.get("compare") or [])
              if isinstance(c, dict) and isinstance(c.get("station"), str)]
    for field, name in named:
        if not station_path(folder, name).exists():
            known = sorted({p.stem if p.suffix == ".yaml" else p.name for p in folder.iterdir()
                            if p.suffix == ".yaml" or (p / "station.yaml").is_file()}) if folder.is_dir() else []
            return (f"{field}: no station '{name}' in {folder}/ "
                    f"({did_you_mean(name, known, 'the stations there', 12)})")
    return None


def read_config(path: str | Path) -> dict:
    """The workflow config file, validated against the config schema with its defaults filled in; a bad one
    raises ValueError with :func:`config_problem`'s line."""
    with open(path) as f:
        cfg = yaml.safe_load(f) or {}
    problem = config_problem(cfg)
    if problem:
        raise ValueError(f"{path}: {problem}")
    for key, sub in _schema()["properties"].items():
        if key not in cfg and "default" in sub:
            cfg[key] = json.loads(json.dumps(sub["default"]))
    return cfg
