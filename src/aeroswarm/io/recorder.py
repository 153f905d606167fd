"""Recording: every group's arrays sampled at the recorder rate, in memory or to HDF5.

File layout (``recording.h5``)::

    /time                         (T,)        s
    /<group>/position_ned         (T, N, 3)   m
    /<group>/velocity_ned         (T, N, 3)   m/s
    /<group>/acceleration_ned     (T, N, 3)   m/s²
    /<group>/attitude_euler       (T, N, 3)   rad (roll, pitch, yaw)
    /<group>/status               (T, N)      0 flying, 1 landed, 2 crashed, 3 diverged
    /<group>/command/<field>      the commands the mode reads (e.g. velocity_ned, yaw)
    /<group>/setpoint/<field>     the autopilot's internal set-points (NaN = unused)
    /<group>/rotor_command, rotor_speed     actuators (quadcopters)
    /static/<name>                scenario geometry that does not change (buildings, waypoints…)

Samples are buffered in blocks and each block is appended and flushed to the file,
so an interrupted run keeps everything up to its last block; ``close`` writes the rest.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from aeroswarm.version import __version__

if TYPE_CHECKING:
    from aeroswarm.core.simulation import Simulation

BLOCK_BYTES = 1 << 20  # target size of one buffered block per field


class Recording:
    """Read access to a recording: ``time``, per-group fields and ``static`` geometry."""

    def __init__(
        self,
        time: np.ndarray,
        groups: dict[str, dict[str, np.ndarray]],
        attributes: dict[str, dict[str, Any]],
        static: dict[str, np.ndarray] | None = None,
    ) -> None:
        self.time = time
        self.groups = groups
        self.attributes = attributes
        self.static = static or {}

    def group(self, name: str | None = None) -> dict[str, np.ndarray]:
        """Fields of group ``name`` (default: the first group)."""
        if name is None:
            name = next(iter(self.groups))
        return self.groups[name]

    @classmethod
    def load(cls, path: str | Path) -> Recording:
        """Read a ``recording.h5`` fully into memory."""
        import h5py

        groups: dict[str, dict[str, np.ndarray]] = {}
        attributes: dict[str, dict[str, Any]] = {}
        static: dict[str, np.ndarray] = {}
        with h5py.File(path, "r") as file:
            time = file["time"][()]
            if "static" in file:
                file["static"].visititems(
                    lambda key, item: (
                        static.__setitem__(key, item[()])
                        if isinstance(item, h5py.Dataset)
                        else None
                    )
                )
            for name, node in file.items():
                if not isinstance(node, h5py.Group) or name == "static":
                    continue
                fields: dict[str, np.ndarray] = {}
                node.visititems(
                    lambda key, item, f=fields: (
                        f.__setitem__(key, item[()]) if isinstance(item, h5py.Dataset) else None
                    )
                )
                groups[name] = fields
                attributes[name] = {key: _plain(value) for key, value in node.attrs.items()}
            attributes["/"] = {key: _plain(value) for key, value in file.attrs.items()}
        return cls(time, groups, attributes, static)


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bytes):
        return value.decode()
    return value


class _MemorySink:
    def __init__(self) -> None:
        self.blocks: dict[str, list[np.ndarray]] = {}
        self.attributes: dict[str, dict[str, Any]] = {}

    def set_attributes(self, node: str, attributes: dict[str, Any]) -> None:
        self.attributes[node] = dict(attributes)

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
        target = self.file if node == "/" else self.file.require_group(node)
        for key, value in attributes.items():
            target.attrs[key] = value

    def write_static(self, name: str, array: np.ndarray) -> None:
        self.file.create_dataset(f"static/{name}", data=array)

    def append(self, key: str, block: np.ndarray) -> None:
        if key not in self.file:
            chunk = (max(1, block.shape[0]), *block.shape[1:])
            self.file.create_dataset(
                key, data=block, maxshape=(None, *block.shape[1:]), chunks=chunk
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


def _recorded_drones(sim: Simulation, drones: int | Literal["all"]) -> dict[str, int]:
    return {
        name: group.n if drones == "all" else min(int(drones), group.n)
        for name, group in sim.groups.items()
    }


def recording_bytes(
    sim: Simulation, rate_hz: float, duration_s: float, drones: int | Literal["all"] = "all"
) -> int:
    """The size [bytes] of the arrays a :class:`Recorder` of ``sim`` writes in
    ``duration_s`` [s] at ``rate_hz`` [Hz]: recorded drones × fields × samples × their
    item size (HDF5 adds a few kilobytes)."""
    samples = int(duration_s * rate_hz) + 2  # the first sample, and the last one at the end
    recorded = _recorded_drones(sim, drones)
    per_sample = 8  # the time
    for name, group in sim.groups.items():
        for array in group.record_fields().values():
            per_sample += recorded[name] * array[:1].nbytes
    return samples * per_sample


class Recorder:
    """A stage that samples every group's ``record_fields()`` at ``rate_hz``."""

    name = "recorder"

    def __init__(
        self,
        sim: Simulation,
        rate_hz: float,
        *,
        path: str | Path | None = None,
        drones: int | Literal["all"] = "all",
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
        self._recorded = _recorded_drones(sim, drones)
        self._groups = list(sim.groups.values())
        sample = {name: group.record_fields() for name, group in sim.groups.items()}
        widest = max(
            self._recorded[name] * int(np.prod(array.shape[1:], dtype=np.int64)) * 8
            for name, fields in sample.items()
            for array in fields.values()
        )
        self._block = int(min(512, max(1, BLOCK_BYTES // max(widest, 1))))
        self._time = np.empty(self._block)
        self._buffers = {
            name: {
                key: np.empty(
                    (self._block, self._recorded[name], *array.shape[1:]), dtype=array.dtype
                )
                for key, array in fields.items()
            }
            for name, fields in sample.items()
        }
        # record_fields() returns the same array objects every time: pair them once.
        self._copies = [
            (self._buffers[name][key], array[: self._recorded[name]])
            for name, fields in sample.items()
            for key, array in fields.items()
        ]
        root = {"aeroswarm_version": __version__, "rate_hz": self.rate_hz, **(attributes or {})}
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
        for group in self._groups:
            group.update_derived()
        for buffer, array in self._copies:
            buffer[row] = array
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
