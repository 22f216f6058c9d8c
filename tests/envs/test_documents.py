"""The one-line pydantic message every file reader gives (``envs/documents.format_validation_error``)."""

from __future__ import annotations

import pytest
from pydantic import BaseModel, ConfigDict, PositiveFloat, ValidationError

from envs.documents import format_validation_error


class _Inner(BaseModel):
    model_config = ConfigDict(extra="forbid")
    tau: PositiveFloat = 1.0


class _Outer(BaseModel):
    model_config = ConfigDict(extra="forbid")
    agent: _Inner = _Inner()
    gamma: PositiveFloat = 0.99


def _error(data: object) -> ValidationError:
    with pytest.raises(ValidationError) as err:
        _Outer.model_validate(data)
    return err.value


def test_the_first_error_names_its_dotted_field_and_counts_the_rest() -> None:
    line = format_validation_error("run.yaml", _error({"agent": {"tau": -1.0}, "gamma": 0.0}))
    assert line == "run.yaml: agent.tau: Input should be greater than 0 (+1 more)"


def test_an_unknown_key_says_so_and_one_error_counts_no_more() -> None:
    assert format_validation_error("f", _error({"agent": {"taux": 1}})) == "f: agent.taux: unknown key"


def test_an_error_of_the_whole_document_is_the_top_level() -> None:
    assert format_validation_error("f", _error([1, 2])).startswith("f: (top level): ")


def test_a_huge_field_name_or_message_stays_one_short_line() -> None:
    line = format_validation_error("f", _error({"agent": {"x" * 10_000: 1}}))
    assert "\n" not in line and len(line) < 120 and line.endswith("...: unknown key"), line
