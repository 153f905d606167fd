"""Reading a recording (``recording.h5``, or one held in memory by the recorder).

File layout::

    /time                         (T,)        s, float64
    /<group>/position_ned         (T, n, 3)   m
    /<group>/velocity_ned         (T, n, 3)   m/s
    /<group>/acceleration_ned     (T, n, 3)   m/s²
    /<group>/attitude_euler       (T, n, 3)   rad (roll, pitch, yaw)
    /<group>/status               (T, n)      0 flying, 1 landed, 2 crashed, 3 diverged
    /<group>/command/<field>      the commands the mode reads (e.g. velocity_ned, yaw)
    /<group>/setpoint/<field>     the autopilot's internal set-points (NaN = unused)
    /<group>/rotor_command, rotor_speed     actuators (quadcopters)
    /<group>/aggregate/<field>    the whole group's measures, every drone (see below)
    /<group>/attributes/<key>     per-drone metadata, (N,) (e.g. rotor_max_speed [rad/s])
    /static/<name>                scenario geometry that does not change (buildings, waypoints…)

``n`` is the number of recorded drones (the first ones of the group, ``recording.drones``)
and ``N`` the number that flew (the group's attribute ``drones``; ``recorded_drones`` is
``n``). Floating-point fields are float64, or float32 with ``recording.dtype: float32``;
the time is always float64. The aggregates, over all ``N`` drones at every sample:

    aggregate/status_counts       (T, 4)      drones flying, landed, crashed, diverged
    aggregate/centroid_ned        (T, 3)      m, mean position of the flying drones
    aggregate/position_std_ned    (T, 3)      m, their standard deviation per axis
    aggregate/position_min_ned    (T, 3)      m, their bounding box, lower corner
    aggregate/position_max_ned    (T, 3)      m, upper corner
    aggregate/velocity_mean_ned   (T, 3)      m/s, their mean velocity
    aggregate/speed_mean          (T,)        m/s, their mean speed
    aggregate/speed_max           (T,)        m/s, their largest speed

(NaN when no drone flies.) Scalars and texts (the kind, the autopilot, the scenario, its
configuration) are HDF5 attributes of the group or of the root; arrays given as
attributes are datasets under ``<group>/attributes``, as HDF5 attributes are limited to
64 KiB. :class:`Recording` reads both into ``attributes[group]``. Datasets are chunked
and compressed (LZF), readable by any HDF5 tool with the LZF filter (h5py has it).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

ATTRIBUTES = "attributes"  # the sub-group of a group that holds its array attributes


class Recording:
    """Read access to a recording: ``time``, per-group fields and ``static`` geometry.

    ``groups[name]`` maps a field's dataset name (``position_ned``, ``command/yaw``…) to
    its array; ``attributes[name]`` holds the group's attributes (``"/"``: the file's).
    """

    def __init__(
        self,
        time: np.ndarray,
        groups: Mapping[str, Mapping[str, np.ndarray]],
        attributes: dict[str, dict[str, Any]],
        static: dict[str, np.ndarray] | None = None,
    ) -> None:
        self.time = time
        self.groups = groups
        self.attributes = attributes
        self.static = static or {}

    def group(self, name: str | None = None) -> Mapping[str, np.ndarray]:
        """Fields of group ``name`` (default: the first group)."""
        if name is None:
            name = next(iter(self.groups))
        return self.groups[name]

    @classmethod
    def load(cls, path: str | Path) -> Recording:
        """Open a ``recording.h5``: the time, attributes and static geometry at once, each
        field when it is first read (then kept), so a reader holds only what it uses."""
        import h5py

        path = Path(path)
        groups: dict[str, Mapping[str, np.ndarray]] = {}
        attributes: dict[str, dict[str, Any]] = {}
        static: dict[str, np.ndarray] = {}
        with h5py.File(path, "r") as file:
            time = file["time"][()]
            if "static" in file:
                static = _datasets(file["static"])
            for name, node in file.items():
                if not isinstance(node, h5py.Group) or name == "static":
                    continue
                attributes[name] = {key: _plain(value) for key, value in node.attrs.items()}
                if ATTRIBUTES in node:
                    attributes[name].update(_datasets(node[ATTRIBUTES]))
                groups[name] = LazyFields(path, name, _field_keys(node))
            attributes["/"] = {key: _plain(value) for key, value in file.attrs.items()}
        return cls(time, groups, attributes, static)


class LazyFields(Mapping[str, np.ndarray]):
    """The fields of one group of a file, each read in full the first time it is used."""

    def __init__(self, path: Path, group: str, keys: list[str]) -> None:
        self._path, self._group, self._keys = path, group, dict.fromkeys(keys)
        self._read: dict[str, np.ndarray] = {}

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in self._read:
            if key not in self._keys:
                raise KeyError(key)
            import h5py

            with h5py.File(self._path, "r") as file:
                self._read[key] = file[f"{self._group}/{key}"][()]
        return self._read[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)

    def __contains__(self, key: object) -> bool:
        return key in self._keys


def _field_keys(node: Any) -> list[str]:
    """The paths of a group's field datasets (not its ``attributes``)."""
    import h5py

    keys: list[str] = []
    node.visititems(
        lambda key, item: (
            keys.append(key)
            if isinstance(item, h5py.Dataset) and not key.startswith(ATTRIBUTES + "/")
            else None
        )
    )
    return keys


def _datasets(node: Any) -> dict[str, Any]:
    """Every dataset under the HDF5 group ``node``, by its path below it."""
    import h5py

    found: dict[str, Any] = {}
    node.visititems(
        lambda key, item: (
            found.__setitem__(key, item[()]) if isinstance(item, h5py.Dataset) else None
        )
    )
    return found


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bytes):
        return value.decode()
    return value
