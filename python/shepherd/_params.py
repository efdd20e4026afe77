"""Keyword arguments shared by the environments: the sheep (Table 1) and a Table 3 row."""

from __future__ import annotations

from typing import Any, Mapping

SheepSpec = str | Mapping[str, Any]
"""A sheep preset name (``"paper"``, ``"paper-45-5"``, ``"paper-044-5-5"``,
``"paper-literal"``) or a dict with an optional ``"preset"`` and any Table 1 field
(``r_separation, r_dog, r_cohesion, w_separation, w_dog, w_cohesion, v_sheep, v_dog,
respond, respond_range``)."""


def sheep_arg(sheep: SheepSpec) -> Any:
    """``sheep`` as the Rust core takes it: a name, or a plain dict."""
    if isinstance(sheep, str):
        return sheep
    if isinstance(sheep, Mapping):
        return dict(sheep)
    raise ValueError(f"sheep: {sheep!r} must be a preset name or a dict of Table 1 parameters")


def env_overrides(**values: Any) -> dict[str, Any]:
    """The Table 3 overrides that were given (``None`` keeps the preset's value)."""
    return {k: v for k, v in values.items() if v is not None}
