"""Shared runs of the integration tests (each costs seconds: computed once per session)."""

import pytest


@pytest.fixture(scope="session")
def quick_ehl_run():
    """The paper's engine at 3600 rpm, one revolution with the coupled EHL law in the scenario's quick settings."""
    import vtmodel
    from vtmodel import engines
    from vtmodel.scenario import QUICK

    return vtmodel.simulate(engines.get(), engine_speed_rpm=3600.0, contact="ehl", revolutions=1.0,
                            nodes=QUICK["nodes"], contact_options={"ehl_step_angle": QUICK["ehl_step_angle"]})
