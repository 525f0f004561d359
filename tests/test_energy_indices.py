# yade-nsd - SPDX-License-Identifier: GPL-2.0-or-later
"""The law's energy-tracker indices: set up once, by one thread, for the tracker in use."""
import pytest

from yade_nsd import measure  # noqa: F401  (imports yade: run through scripts/run-tests)


def elastic_energy():
    """Sum of (2/5) K_n delta^(5/2) over the contacts, from the geometry the law used (frictionless)."""
    from yade import O
    return sum(0.4 * I.phys.kno * I.geom.penetrationDepth ** 2.5 for I in O.interactions if I.isReal)


def loaded_column(yade, N, threads):
    from yade_nsd import scenes
    scenes.column_1d(N, en=0.5, preloaded=True)
    yade.O.engines[2].ompThreads = threads
    yade.O.trackEnergy = True


def test_first_step_with_two_threads_books_every_contact(yade):
    """All threads meet the energy tracker for the first time in the same loop: each contact's elastic
    energy must land in the one 'elastPotential' entry (repeated: a race shows only sometimes)."""
    for _ in range(20):
        loaded_column(yade, 400, threads=2)
        yade.O.step()
        E = yade.O.energy
        assert E["elastPotential"] == pytest.approx(elastic_energy(), rel=1e-9)
        assert E.total() == pytest.approx(sum(v for _, v in E.items()), rel=1e-12, abs=1e-300)


@pytest.mark.parametrize("threads", [1, 2])
def test_energy_tracking_survives_a_cleared_tracker(yade, threads):
    loaded_column(yade, 50, threads)
    O = yade.O
    O.run(10, True)
    assert O.energy["elastPotential"] == pytest.approx(elastic_energy(), rel=1e-9)
    O.energy.clear()
    O.run(10, True)
    assert {"elastPotential", "viscDissip"} <= set(O.energy.keys())
    assert O.energy["elastPotential"] == pytest.approx(elastic_energy(), rel=1e-9)
