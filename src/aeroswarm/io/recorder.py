"""Recording: every group's arrays sampled at the recorder rate, in memory or to HDF5.

The layout of ``recording.h5`` is in :mod:`aeroswarm.io.recording`. By default
(``drones="auto"``) every drone of a group is recorded up to ``AUTO_DRONES``, and above
that the first ``AUTO_DRONES``; every group's aggregates (centroid, spread, mean
velocity, status counts…) cover all its drones either way. ``"all"`` records everyone,
an int the first ones; ``dtype="float32"`` halves the floating-point fields.

Samples are buffered in blocks and each block is appended and flushed to the file,
so an interrupted run keeps everything up to its last block; ``close`` writes the rest.
Datasets are chunked (about ``CHUNK_BYTES`` a chunk, split along the drones when a
block of samples is larger) and compressed with LZF.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from aeroswarm.io.aggregates import AGGREGATES, aggregate_sample
from aeroswarm.io.recording import ATTRIBUTES, Recording
from aeroswarm.version import __version__

if TYPE_CHECKING:
    from aeroswarm.core.simulation import Simulation

__all__ = ["AUTO_DRONES", "Recorder", "Recording", "recorded_drones", "recording_bytes"]

BLOCK_BYTES = 1 << 20  # target size of one buffered block per field
CHUNK_BYTES = 1 << 20  # target size of one chunk of a dataset (before compression)
AUTO_DRONES = 1000  # drones="auto" records every drone of a group up to this many
COMPRESSION = "lzf"  # fast: about as fast as writing raw data (measured in issue 15)

Drones = int | Literal["all", "auto"]
Dtype = Literal["float64", "float32"]


class _MemorySink:
    def __init__(self) -> None:
        self.blocks: dict[str, list[np.ndarray]] = {}
        self.attributes: dict[str, dict[str, Any]] = {}

    def set_attributes(self, node: str, attributes: dict[str, Any]) -> None:
        self.attributes[node] = {
            key: value.copy() if isinstance(value, np.ndarray) else value
            for key, value in attributes.items()
        }

    def write_static(self, name: str, array: np.ndarray) -> None:
        pass  # kept by the recorder itself

    def append(self, key: str, block: np.ndarray) -> None:
        self.blocks.setdefault(key, []).append(block.copy())

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass


class _HDF5Sink:
    def __init__(self, path: Path) -> None:
        import h5py

        self.file = h5py.File(path, "w")

    def set_attributes(self, node: str, attributes: dict[str, Any]) -> None:
        """Scalars and texts as HDF5 attributes; arrays (per-drone metadata, which can
        exceed an attribute's 64 KiB) as datasets under ``<node>/attributes``."""
        target = self.file if node == "/" else self.file.require_group(node)
        for key, value in attributes.items():
            if isinstance(value, np.ndarray) and value.ndim > 0 and node != "/":
                self.file.create_dataset(f"{node}/{ATTRIBUTES}/{key}", data=value)
            else:
                target.attrs[key] = value

    def write_static(self, name: str, array: np.ndarray) -> None:
        self.file.create_dataset(f"static/{name}", data=array)

    def append(self, key: str, block: np.ndarray) -> None:
        if key not in self.file:
            self.file.create_dataset(
                key,
                data=block,
                maxshape=(None, *block.shape[1:]),
                chunks=_chunks(block.shape, block.dtype.itemsize),
                compression=COMPRESSION,
            )
            return
        dataset = self.file[key]
        start = dataset.shape[0]
        dataset.resize(start + block.shape[0], axis=0)
        dataset[start:] = block

    def flush(self) -> None:
        self.file.flush()

    def close(self) -> None:
        self.file.close()


def _chunks(shape: tuple[int, ...], itemsize: int) -> tuple[int, ...]:
    """A block's samples in one chunk of at most about ``CHUNK_BYTES`` (fewer drones in it
    when the block is larger): (samples, drones, …)."""
    rows = max(1, shape[0])
    if len(shape) == 1:
        return (rows,)
    inner = int(np.prod(shape[2:], dtype=np.int64)) * itemsize
    most = max(1, CHUNK_BYTES // max(rows * inner, 1))
    pieces = max(1, -(-shape[1] // most))  # as many chunks as needed, of even sizes
    return (rows, max(1, -(-shape[1] // pieces)), *shape[2:])


def recorded_drones(groups: Mapping[str, Any], drones: Drones = "auto") -> dict[str, int]:
    """How many drones (the first ones) of each group a recorder with ``drones`` records."""
    if drones == "all":
        return {name: group.n for name, group in groups.items()}
    limit = AUTO_DRONES if drones == "auto" else int(drones)
    return {name: min(limit, group.n) for name, group in groups.items()}


def recording_notice(groups: Mapping[str, Any], drones: Drones = "auto") -> str | None:
    """The line that says which drones are recorded, when not all of them are (else None)."""
    recorded = recorded_drones(groups, drones)
    partly = [(name, group.n) for name, group in groups.items() if recorded[name] < group.n]
    if not partly:
        return None
    parts = ", ".join(f"{recorded[name]:,} of {n:,} {name}" for name, n in partly)
    return (
        f"recording the first {parts} and the aggregates of every drone; "
        "recording.drones: all records everyone"
    )


def _recorded_dtype(dtype: np.dtype, recorded: Dtype) -> np.dtype:
    return np.dtype(recorded) if np.issubdtype(dtype, np.floating) else dtype


def _sample_bytes(array: np.ndarray, drones: int, dtype: Dtype) -> int:
    """Bytes of one sample of ``drones`` rows of the field ``array`` (N, …) as recorded."""
    return drones * array[:1].size * _recorded_dtype(array.dtype, dtype).itemsize


def recording_bytes(
    sim: Simulation,
    rate_hz: float,
    duration_s: float,
    drones: Drones = "auto",
    dtype: Dtype = "float64",
) -> int:
    """The size [bytes] of the arrays a :class:`Recorder` of ``sim`` writes in
    ``duration_s`` [s] at ``rate_hz`` [Hz], before compression: samples × (the recorded
    drones' fields + the aggregates) + the per-drone attributes (HDF5 adds a few
    kilobytes; LZF makes the file smaller)."""
    period = sim.clock.period(rate_hz, "rates.record_hz")
    samples = sim.clock.steps(duration_s) // period + 1  # at t = 0 and every period after
    recorded = recorded_drones(sim.groups, drones)
    per_sample = 8  # the time
    fixed = 0
    for name, group in sim.groups.items():
        for array in group.record_fields().values():
            per_sample += (
                recorded[name] * array[:1].size * _recorded_dtype(array.dtype, dtype).itemsize
            )
        for shape, floating in AGGREGATES.values():
            per_sample += int(np.prod(shape, dtype=np.int64)) * (
                np.dtype(dtype).itemsize if floating else np.dtype(np.int32).itemsize
            )
        fixed += sum(
            value.nbytes
            for value in group.record_attributes().values()
            if isinstance(value, np.ndarray) and value.ndim > 0
        )
    return samples * per_sample + fixed


class Recorder:
    """A stage that samples every group's ``record_fields()`` and aggregates at ``rate_hz``."""

    name = "recorder"

    def __init__(
        self,
        sim: Simulation,
        rate_hz: float,
        *,
        path: str | Path | None = None,
        drones: Drones = "auto",
        dtype: Dtype = "float64",
        attributes: dict[str, Any] | None = None,
    ) -> None:
        """``attributes``: scalars and texts for the file's root (the scenario, its seed
        and configuration), beside the version and the rate."""
        self.rate_hz = float(rate_hz)
        self.path = Path(path) if path is not None else None
        self._sink = _HDF5Sink(self.path) if self.path is not None else _MemorySink()
        self._last_step = -1
        self._count = 0
        self._filled = 0
        self._closed = False
        self._recorded = recorded_drones(sim.groups, drones)
        self._groups = dict(sim.groups)
        sample = {name: group.record_fields() for name, group in sim.groups.items()}
        widest = max(
            _sample_bytes(array, self._recorded[name], dtype)
            for name, fields in sample.items()
            for array in fields.values()
        )
        self._block = int(min(512, max(1, BLOCK_BYTES // max(widest, 1))))
        self._time = np.empty(self._block)
        self._buffers = {
            name: {
                key: np.empty(
                    (self._block, self._recorded[name], *array.shape[1:]),
                    dtype=_recorded_dtype(array.dtype, dtype),
                )
                for key, array in fields.items()
            }
            for name, fields in sample.items()
        }
        for name in sample:
            self._buffers[name].update(
                {
                    f"aggregate/{key}": np.empty(
                        (self._block, *shape), dtype=np.dtype(dtype) if floating else np.int32
                    )
                    for key, (shape, floating) in AGGREGATES.items()
                }
            )
        # record_fields() returns the same array objects every time: pair them once.
        self._copies = [
            (self._buffers[name][key], array[: self._recorded[name]])
            for name, fields in sample.items()
            for key, array in fields.items()
        ]
        root = {"aeroswarm_version": __version__, "rate_hz": self.rate_hz, **(attributes or {})}
        root["dtype"] = str(dtype)
        self._sink.set_attributes("/", root)
        self._static = {name: np.asarray(array) for name, array in sim.static.items()}
        for name, array in self._static.items():
            self._sink.write_static(name, array)
        for name, group in sim.groups.items():
            self._sink.set_attributes(
                name,
                {
                    **group.record_attributes(),
                    "drones": group.n,
                    "recorded_drones": self._recorded[name],
                },
            )

    def __call__(self, sim: Simulation) -> None:
        if self._closed or sim.step_index == self._last_step:
            return
        self._last_step = sim.step_index
        row = self._filled
        self._time[row] = sim.time
        for group in self._groups.values():
            group.update_derived()
        for buffer, array in self._copies:
            buffer[row] = array
        for name, group in self._groups.items():
            buffers = self._buffers[name]
            out = {key: buffers[f"aggregate/{key}"][row : row + 1] for key in AGGREGATES}
            aggregate_sample(group.position_ned, group.velocity_ned, group.status.code, out)
        self._filled += 1
        self._count += 1
        if self._filled == self._block:
            self._write()

    def sample_if_due(self, sim: Simulation) -> None:
        """Record the current state if it falls on a recorder tick (end of a run)."""
        period = sim.clock.period(self.rate_hz, "rates.record_hz")
        if sim.step_index % period == 0:
            self(sim)

    def _write(self) -> None:
        if self._filled == 0:
            return
        rows = self._filled
        self._sink.append("time", self._time[:rows])
        for name, buffers in self._buffers.items():
            for key, buffer in buffers.items():
                self._sink.append(f"{name}/{key}", buffer[:rows])
        self._sink.flush()
        self._filled = 0

    @property
    def samples(self) -> int:
        return self._count

    def recording(self) -> Recording:
        """Everything recorded so far."""
        if isinstance(self._sink, _HDF5Sink):
            self._write()
            return Recording.load(self.path)
        sink = self._sink
        pending = {"time": self._time[: self._filled]}
        for name, buffers in self._buffers.items():
            for key, buffer in buffers.items():
                pending[f"{name}/{key}"] = buffer[: self._filled]

        def gather(key: str) -> np.ndarray:
            return np.concatenate([*sink.blocks.get(key, []), pending[key]], axis=0)

        groups = {
            name: {key: gather(f"{name}/{key}") for key in buffers}
            for name, buffers in self._buffers.items()
        }
        attributes = {node: dict(values) for node, values in sink.attributes.items()}
        return Recording(gather("time"), groups, attributes, dict(self._static))

    def close(self) -> None:
        if self._closed:
            return
        self._write()
        self._sink.close()
        self._closed = True
