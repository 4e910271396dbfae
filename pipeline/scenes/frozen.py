"""The base of every scene model: frozen, no unknown key, a boolean or a text never read as a
number, and each field's docstring its description (the JSON Schema's, docs/scenes.md's); the float types
the models share."""

from __future__ import annotations

import functools
from typing import Annotated, Any, Literal, get_args, get_origin

from pydantic import BaseModel, ConfigDict, Field, model_validator

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False)]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]


def _takes_bool(tp: Any) -> bool:
    """Whether the annotation ``tp`` accepts a boolean anywhere (``bool`` among its types)."""
    return tp is bool or any(_takes_bool(a) for a in get_args(tp))


def _takes_str(tp: Any) -> bool:
    """Whether the annotation ``tp`` accepts a text anywhere (``str``, or a ``Literal`` of texts)."""
    if get_origin(tp) is Literal:
        return any(isinstance(a, str) for a in get_args(tp))
    return tp is str or any(_takes_str(a) for a in get_args(tp))


def _not_a_number(value: Any) -> str | None:
    """``"bool"`` where ``value`` (or an item of it, a list or tuple) is a boolean, ``"text"``
    where it is a text that reads as a number (``"20"``), else None."""
    for v in value if isinstance(value, list | tuple) else (value,):
        if isinstance(v, bool):
            return "bool"
        if isinstance(v, str):
            try:
                float(v)
            except ValueError:
                continue
            return "text"
    return None


class Frozen(BaseModel):
    """A scene part: frozen, no unknown key, no boolean and no quoted number where a number goes."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False, use_attribute_docstrings=True)
    # the docstring under each field is its description: in the JSON Schema of the scenario
    # files and in docs/scenes.md (``pipeline.scenes.schema``); a trailing [...] gives its units

    @model_validator(mode="before")
    @classmethod
    def _numbers_are_numbers(cls, data: Any) -> Any:
        """Booleans and quoted numbers are not numbers: ``grains: true`` and ``grains: "20"``
        are refused, not read as 1 and 20 (other texts are pydantic's to refuse)."""
        if isinstance(data, dict):
            no_bool, no_text = numeric_fields(cls), textless_fields(cls)
            for key, value in data.items():
                if type(value) is float or type(value) is int:
                    continue  # a number (a bool's type is bool): what almost every value is
                wrong = _not_a_number(value)
                if wrong == "bool" and key in no_bool:
                    raise ValueError(
                        f"{key}: must not be true or false; give a number (or what the key allows)"
                    )
                if wrong == "text" and key in no_text:
                    raise ValueError(
                        f"{key}: {value!r} is a number in quotes (a text); write it without them"
                    )
        return data


@functools.cache
def numeric_fields(model: type[BaseModel]) -> frozenset[str]:
    """The fields of ``model`` that take no boolean."""
    return frozenset(k for k, f in model.model_fields.items() if not _takes_bool(f.annotation))


@functools.cache
def textless_fields(model: type[BaseModel]) -> frozenset[str]:
    """The fields of ``model`` that take no text."""
    return frozenset(k for k, f in model.model_fields.items() if not _takes_str(f.annotation))
