import numpy as np
import pytest

from geodmp_drake.station import make_station_plant
from geodmp_drake.systems.plant_state_context import PlantStateContext, shared_state_context

pytestmark = pytest.mark.drake


def test_shared_context_is_set_only_on_a_new_state_and_matches_a_fresh_context():
    station = make_station_plant("pen")
    plant, frame = station.plant, station.tcp_frame
    shared = shared_state_context(plant)
    assert shared_state_context(plant) is shared
    rng = np.random.default_rng(0)
    x1, x2 = rng.uniform(-1.0, 1.0, (2, plant.num_multibody_states()))
    ctx = shared.at(x1)
    X1 = frame.CalcPoseInWorld(ctx).GetAsMatrix4()
    assert shared.at(x1.copy()) is ctx
    np.testing.assert_array_equal(plant.GetPositionsAndVelocities(ctx), x1)
    shared.at(x2)
    np.testing.assert_array_equal(plant.GetPositionsAndVelocities(ctx), x2)
    fresh = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(fresh, x2)
    np.testing.assert_array_equal(frame.CalcPoseInWorld(ctx).GetAsMatrix4(),
                                  frame.CalcPoseInWorld(fresh).GetAsMatrix4())
    shared.at(x1)
    np.testing.assert_array_equal(frame.CalcPoseInWorld(ctx).GetAsMatrix4(), X1)


def test_plant_state_context_refuses_a_non_plant():
    with pytest.raises(ValueError, match="plant"):
        PlantStateContext(object())
