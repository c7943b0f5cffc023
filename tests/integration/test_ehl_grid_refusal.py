"""A coupled run on a grid too coarse for the contact is refused by the contact solver (issue 14 item 4)."""

import pytest

import vtmodel
from contact import ParameterError
from vtmodel import engines


def test_simulate_with_too_few_ehl_nodes_raises_the_solvers_refusal():
    # 32 nodes gave h_min = -353 nm before (35 nm converged): now the contact solver refuses the grid
    with pytest.raises(ParameterError) as info:
        vtmodel.simulate(engines.get(), engine_speed_rpm=3000.0, contact="ehl", nodes=32, revolutions=1.0)
    assert info.value.field == "nodes" and ">=" in info.value.allowed
