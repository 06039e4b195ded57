"""One C++ sink for several signals (geodmp_drake.shared_log): each signal's log equals its own logger's."""
import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.systems.analysis import Simulator  # noqa: E402
from pydrake.systems.framework import DiagramBuilder  # noqa: E402
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, Sine  # noqa: E402

from geodmp_drake.shared_log import add_shared_log  # noqa: E402


def test_each_slice_reads_what_its_own_logger_records():
    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(np.array([1.0, 2.0, 3.0]), np.array([1.0, 3.0, 7.0]), np.zeros(3)))
    const = builder.AddSystem(ConstantVectorSource([4.0, -5.0]))
    ports = {"wave": sine.get_output_port(0), "const": const.get_output_port()}
    shared = add_shared_log(builder, ports, 0.01, "log_both")
    alone = {name: LogVectorOutput(port, builder, 0.01) for name, port in ports.items()}
    sim = Simulator(builder.Build())
    sim.AdvanceTo(0.5)
    ctx = sim.get_context()
    assert set(shared) == {"wave", "const"} and shared["wave"].get_name() == "wave"
    for name in ports:
        mine, ref = shared[name].FindLog(ctx), alone[name].FindLog(ctx)
        assert mine.num_samples() == ref.num_samples() == 51
        np.testing.assert_array_equal(mine.sample_times(), ref.sample_times())
        np.testing.assert_array_equal(mine.data(), ref.data())
    assert shared["const"].FindLog(ctx).data().shape == (2, 51)


def test_bad_input_is_refused():
    builder = DiagramBuilder()
    const = builder.AddSystem(ConstantVectorSource([1.0]))
    with pytest.raises(ValueError, match="ports: expected at least one"):
        add_shared_log(builder, {}, 0.01, "log")
    for period in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="period: expected a logging period > 0 s"):
            add_shared_log(builder, {"c": const.get_output_port()}, period, "log")
