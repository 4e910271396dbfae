"""The base of every scene model: frozen, no unknown key, a boolean never read as a number, and
each field's docstring its description (the JSON Schema's, docs/scenes.md's); the float types
the models share."""

from __future__ import annotations

import functools
from typing import Annotated, Any, get_args

from pydantic import BaseModel, ConfigDict, Field, model_validator

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False)]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]


def _takes_bool(tp: Any) -> bool:
    """Whether the annotation ``tp`` accepts a boolean anywhere (``bool`` among its types)."""
    return tp is bool or any(_takes_bool(a) for a in get_args(tp))


def _has_bool(value: Any) -> bool:
    return isinstance(value, bool) or (
        isinstance(value, list | tuple) and any(isinstance(v, bool) for v in value)
    )


class Frozen(BaseModel):
    """A scene part: frozen, no unknown key, no boolean where a number goes."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False, use_attribute_docstrings=True)
    # the docstring under each field is its description: in the JSON Schema of the scenario
    # files and in docs/scenes.md (``pipeline.scenes.schema``); a trailing [...] gives its units

    @model_validator(mode="before")
    @classmethod
    def _no_bool_as_number(cls, data: Any) -> Any:
        """Booleans are not numbers: ``grains: true`` is refused, not read as 1."""
        if isinstance(data, dict):
            numeric = numeric_fields(cls)
            for key, value in data.items():
                if _has_bool(value) and key in numeric:
                    raise ValueError(
                        f"{key}: must not be true or false; give a number (or what the key allows)"
                    )
        return data


@functools.cache
def numeric_fields(model: type[BaseModel]) -> frozenset[str]:
    """The fields of ``model`` that take no boolean."""
    return frozenset(k for k, f in model.model_fields.items() if not _takes_bool(f.annotation))
