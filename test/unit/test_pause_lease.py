"""The simulator's pause as leases (sim/pause_lease.py), on an injected wall clock."""
import pytest

from rosplan_multirobot.sim.pause_lease import PauseLeases


def test_a_pause_not_renewed_lapses_and_the_simulator_runs_again():
    leases = PauseLeases(lease=3.0)
    assert leases.hold("/rosplan_mission", now=10.0)
    assert leases.expire(12.9) == [] and leases.paused
    # the mission was killed: nobody renews
    assert leases.expire(13.0) == ["/rosplan_mission"]
    assert not leases.paused


def test_renewals_keep_the_pause():
    leases = PauseLeases(lease=3.0)
    leases.hold("/m", now=0.0)
    for t in (2.0, 4.0, 6.0, 8.0):
        assert not leases.hold("/m", now=t)          # a renewal, not a new pause
        assert leases.expire(t + 2.9) == []
    assert leases.paused
    assert leases.expire(11.0) == ["/m"]


def test_paused_while_any_holder_is_live():
    leases = PauseLeases(lease=5.0)
    leases.hold("/rosplan_mission", now=0.0)
    leases.hold("/nav_multirobot", now=1.0)
    assert leases.release("/nav_multirobot") == ["/nav_multirobot"]
    assert leases.paused and leases.holders == ["/rosplan_mission"]
    assert leases.expire(5.0) == ["/rosplan_mission"]
    assert not leases.paused


def test_an_unpause_from_a_node_holding_no_pause_ends_every_pause():
    leases = PauseLeases(lease=5.0)
    leases.hold("/a", now=0.0)
    leases.hold("/b", now=0.0)
    assert leases.release("/rosservice_123") == ["/a", "/b"]
    assert not leases.paused
    assert leases.release("/a") == []


@pytest.mark.parametrize("lease", [0.0, -1.0, float("nan"), float("inf"), "5"])
def test_a_bad_lease_is_refused(lease):
    with pytest.raises(ValueError):
        PauseLeases(lease=lease)
