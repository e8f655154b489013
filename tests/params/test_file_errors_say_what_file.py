"""A parameter file that cannot be read is named as a parameter file, with its path: the
user sees which of the files given (parameters, scenario, gains) is wrong."""

from __future__ import annotations

import re

import pytest

from petrel_ctrl import params
from petrel_ctrl.errors import ParameterError


def test_a_missing_parameter_file_is_named_as_one(tmp_path):
    p = tmp_path / "nope.toml"
    with pytest.raises(ParameterError, match="^" + re.escape(f"parameter file {str(p)!r} cannot be read")):
        params.load(p)


def test_a_folder_given_as_the_parameter_file_is_named_as_one(tmp_path):
    with pytest.raises(ParameterError,
                       match="^" + re.escape(f"parameter file {str(tmp_path)!r} is a folder, not a file")):
        params.load(tmp_path)
