"""Several signals logged by one C++ ``VectorLogSink``, read back one signal at a time.

    logs = add_shared_log(builder, {"phase": port_a, "torque": port_b}, period, name="log_control")
    logs["torque"].FindLog(context).data()     # (size of port_b, samples), as a logger of port_b alone would give

A ``VectorLogSink`` is a publish event and a log of its own: a diagram that logs eight signals at the control
period pays eight events per period.  Here a ``Multiplexer`` stacks the signals and one sink records them; each
:class:`LogSlice` answers ``FindLog`` with the rows of its signal, so readers of the separate loggers' logs
(``data()``, ``sample_times()``, ``num_samples()``) read the same values.
"""
from __future__ import annotations

from pydrake.systems.primitives import LogVectorOutput, Multiplexer

__all__ = ["LogSlice", "SlicedLog", "add_shared_log"]


class SlicedLog:
    """Rows ``rows`` of a ``VectorLog``: ``data()`` (rows, samples), ``sample_times()``, ``num_samples()``."""

    def __init__(self, log, rows: slice):
        self._log, self._rows = log, rows

    def data(self):
        return self._log.data()[self._rows]

    def sample_times(self):
        return self._log.sample_times()

    def num_samples(self) -> int:
        return self._log.num_samples()


class LogSlice:
    """One signal of a shared sink: ``FindLog(root_context)`` gives its :class:`SlicedLog`."""

    def __init__(self, sink, rows: slice, name: str):
        self.sink, self._rows, self._name = sink, rows, name

    def FindLog(self, context) -> SlicedLog:  # noqa: N802 (the name of VectorLogSink's method)
        return SlicedLog(self.sink.FindLog(context), self._rows)

    def get_name(self) -> str:
        return self._name


def add_shared_log(builder, ports: dict, period: float, name: str) -> dict:
    """``{signal name: LogSlice}`` of one ``VectorLogSink`` (named ``name``, its multiplexer ``name + "_mux"``)
    that records every output port of ``ports`` (``{signal name: port}``, in that order) each ``period`` [s]."""
    if not ports:
        raise ValueError("ports: expected at least one output port to log, got none")
    if not period > 0.0:
        raise ValueError(f"period: expected a logging period > 0 s, got {period}")
    sizes = [port.size() for port in ports.values()]
    mux = builder.AddNamedSystem(name + "_mux", Multiplexer(sizes))
    for i, port in enumerate(ports.values()):
        builder.Connect(port, mux.get_input_port(i))
    sink = LogVectorOutput(mux.get_output_port(), builder, period)
    sink.set_name(name)
    slices, start = {}, 0
    for signal, size in zip(ports, sizes):
        slices[signal] = LogSlice(sink, slice(start, start + size), signal)
        start += size
    return slices
