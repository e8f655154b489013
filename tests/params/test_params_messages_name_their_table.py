"""Each section of a vehicle names a value out of range by the TOML table it is read from
and its key ("environment.rho = ..."), for every scalar value of every section: the
table names are those of the bundled parameter files (petrel_ctrl/data/petrel.toml), written
out here."""

from __future__ import annotations

import dataclasses
import re

import pytest

from petrel_ctrl.errors import ParameterError

# the Vehicle's sections whose scalars are read from a table of the same name
TABLES = ("added_mass", "energy", "environment", "geometry", "mass", "propeller", "viscous")


@pytest.mark.parametrize("section", TABLES)
def test_a_value_out_of_range_is_named_by_its_table_and_key(r1, section):
    obj = getattr(r1, section)
    scalars = [f.name for f in dataclasses.fields(obj) if isinstance(getattr(obj, f.name), float)]
    refused = 0
    for name in scalars:
        for bad in (-1e12, 1e12):
            try:
                dataclasses.replace(obj, **{name: bad})
            except ParameterError as exc:
                assert re.match(rf"{section}\.{name} = ", str(exc)), str(exc)
                refused += 1
    # every scalar has a finite bound on at least one side
    assert refused >= len(scalars) > 0
