"""recording.drones (auto, all, a number), recording.dtype, the aggregates and the per-drone
metadata: what the file holds, what Recording reads back, and the size estimate."""

import h5py
import numpy as np
import pytest

from aeroswarm import Simulation
from aeroswarm.core.status import Status
from aeroswarm.io.aggregates import AGGREGATES, aggregate_sample
from aeroswarm.io.recorder import AUTO_DRONES, Recording, recording_notice
from aeroswarm.scenarios.loading import load_scenario
from aeroswarm.scenarios.run_folder import plan_run, run_to_folder

FAST_FLOCK = {
    "fidelity": "fast",
    "obstacles": None,
    "duration": 0.2,
    "plots": False,
    "rates": {"physics_hz": 20.0, "swarm_hz": 20.0, "metrics_hz": 1.0},
}


def fast_flock(drones: int, **overrides) -> Simulation:
    return Simulation.from_scenario("flocking", drones=drones, **{**FAST_FLOCK, **overrides})


@pytest.mark.parametrize(
    ("drones", "setting", "recorded"),
    [
        (AUTO_DRONES, "auto", AUTO_DRONES),
        (AUTO_DRONES + 1, "auto", AUTO_DRONES),
        (AUTO_DRONES + 1, "all", AUTO_DRONES + 1),
        (12, 5, 5),
        (12, 50, 12),
    ],
)
def test_which_drones_are_recorded(drones, setting, recorded):
    sim = fast_flock(drones, recording={"drones": setting})
    sim.run()
    recording = sim.recording
    fields = recording.group()
    assert fields["position_ned"].shape == (3, recorded, 3)
    assert fields["status"].shape == (3, recorded)
    assert np.array_equal(fields["position_ned"][-1], sim.group.position_ned[:recorded])
    attributes = recording.attributes["point_masses"]
    assert attributes["drones"] == drones and attributes["recorded_drones"] == recorded
    notice = recording_notice(sim.groups, setting)
    if recorded == drones:
        assert notice is None
    else:
        assert f"first {recorded:,} of {drones:,} point_masses" in notice
        assert "recording.drones: all" in notice and "\n" not in notice


def test_auto_is_the_default():
    assert load_scenario("flocking").recording.drones == "auto"
    assert load_scenario("flocking").recording.dtype == "float64"


def test_the_aggregates_cover_every_drone(tmp_path):
    sim = fast_flock(40, recording={"drones": 3}, record=tmp_path / "r.h5")
    sim.run()
    sim.close()
    recording = Recording.load(tmp_path / "r.h5")
    fields = recording.group()
    assert fields["position_ned"].shape[1] == 3
    counts = fields["aggregate/status_counts"]
    assert counts.shape == (3, len(Status)) and np.all(counts.sum(axis=1) == 40)
    position, velocity = sim.group.position_ned, sim.group.velocity_ned
    assert np.allclose(fields["aggregate/centroid_ned"][-1], position.mean(axis=0))
    assert np.allclose(fields["aggregate/position_std_ned"][-1], position.std(axis=0))
    assert np.allclose(fields["aggregate/position_min_ned"][-1], position.min(axis=0))
    assert np.allclose(fields["aggregate/position_max_ned"][-1], position.max(axis=0))
    assert np.allclose(fields["aggregate/velocity_mean_ned"][-1], velocity.mean(axis=0))
    speed = np.linalg.norm(velocity, axis=1)
    assert np.isclose(fields["aggregate/speed_mean"][-1], speed.mean())
    assert np.isclose(fields["aggregate/speed_max"][-1], speed.max())
    with h5py.File(tmp_path / "r.h5") as file:
        for name in AGGREGATES:
            assert file[f"point_masses/aggregate/{name}"].shape[0] == 3


def test_aggregates_are_over_the_flying_drones():
    position = np.array([[0.0, 0.0, -10.0], [2.0, 4.0, -12.0], [100.0, 100.0, 0.0]])
    velocity = np.array([[1.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    status = np.array([Status.FLYING, Status.FLYING, Status.CRASHED], dtype=np.int8)
    out = {name: np.zeros((1, *shape)) for name, (shape, _) in AGGREGATES.items()}
    aggregate_sample(position, velocity, status, out)
    assert np.array_equal(out["status_counts"][0], [2, 0, 1, 0])
    assert np.array_equal(out["centroid_ned"][0], [1.0, 2.0, -11.0])
    assert np.array_equal(out["position_max_ned"][0], [2.0, 4.0, -10.0])
    assert np.array_equal(out["velocity_mean_ned"][0], [2.0, 0.0, 0.0])
    assert out["speed_max"][0] == 3.0
    aggregate_sample(position, velocity, np.full(3, Status.LANDED, dtype=np.int8), out)
    assert np.array_equal(out["status_counts"][0], [0, 3, 0, 0])
    assert np.all(np.isnan(out["centroid_ned"])) and np.isnan(out["speed_mean"][0])


def test_float32_halves_the_floating_point_fields(tmp_path):
    wide = Simulation.from_scenario("controller", duration=0.5, drones=3, record=tmp_path / "a.h5")
    narrow = Simulation.from_scenario(
        "controller",
        duration=0.5,
        drones=3,
        recording={"dtype": "float32"},
        record=tmp_path / "b.h5",
    )
    for sim in (wide, narrow):
        sim.run()
        sim.close()
    a, b = Recording.load(tmp_path / "a.h5"), Recording.load(tmp_path / "b.h5")
    assert b.time.dtype == np.float64 and np.array_equal(a.time, b.time)
    assert set(a.group()) == set(b.group())
    for key, array in a.group().items():
        narrowed = b.group()[key]
        if array.dtype == np.float64:
            assert narrowed.dtype == np.float32, key
            assert np.array_equal(narrowed, array.astype(np.float32), equal_nan=True), key
        else:
            assert narrowed.dtype == array.dtype and np.array_equal(narrowed, array), key
    assert b.attributes["/"]["dtype"] == "float32"


@pytest.mark.parametrize(
    ("drones", "recording"),
    [(3, {"dtype": "float32"}), (AUTO_DRONES + 5, {}), (AUTO_DRONES + 5, {"dtype": "float32"})],
)
def test_the_size_estimate_matches_the_file(tmp_path, drones, recording):
    overrides = {**FAST_FLOCK, "drones": drones, "recording": recording}
    planned = plan_run(load_scenario("flocking", overrides=overrides), name="f", out=tmp_path)
    run_to_folder(planned)
    written = written_bytes(tmp_path / "recording.h5")
    assert written <= planned.recording_bytes <= 1.01 * written


def written_bytes(path) -> int:
    """Bytes of the recorded arrays (not the static geometry), before compression."""
    names: list[str] = []
    total = 0
    with h5py.File(path) as file:
        file.visit(names.append)
        for name in names:
            if isinstance(file[name], h5py.Dataset) and not name.startswith("static"):
                total += file[name].nbytes
    return total


def test_per_drone_metadata_is_a_dataset(tmp_path):
    sim = Simulation.from_scenario("controller", duration=0.1, drones=4, record=tmp_path / "r.h5")
    sim.run()
    in_memory = Simulation.from_scenario("controller", duration=0.1, drones=4)
    in_memory.run()
    sim.close()
    expected = sim.group.physics["rotor_max_speed"]
    with h5py.File(tmp_path / "r.h5") as file:
        assert np.array_equal(file["quadcopters/attributes/rotor_max_speed"][()], expected)
        assert "rotor_max_speed" not in file["quadcopters"].attrs
    for recording in (Recording.load(tmp_path / "r.h5"), in_memory.recording):
        assert np.array_equal(recording.attributes["quadcopters"]["rotor_max_speed"], expected)
        assert recording.attributes["quadcopters"]["drones"] == 4
        assert not any(key.startswith("attributes/") for key in recording.group())


def test_plots_and_replay_of_a_partial_float32_recording(tmp_path):
    from aeroswarm.gui.replay import load_run, write_html_replay

    overrides = {
        **FAST_FLOCK,
        "drones": 8,
        "duration": 0.5,
        "plots": True,
        "video": True,
        "recording": {"drones": 3, "dtype": "float32"},
    }
    planned = plan_run(load_scenario("flocking", overrides=overrides), name="f", out=tmp_path)
    result = run_to_folder(planned)
    assert {path.name for path in result.plots} >= {"map.png", "swarm.png", "flight.gif"}
    recording = load_run(tmp_path)
    assert recording.group()["position_ned"].dtype == np.float32
    assert write_html_replay(recording, tmp_path / "replay.html").stat().st_size > 0


def test_the_notice_names_the_groups_recorded_in_part():
    fleet = [{"drones": 3}, {"vehicle": "point-mass", "drones": 9, "name": "swarm"}]
    sim = Simulation.from_scenario("controller", groups=fleet, duration=0.1, record=False)
    assert recording_notice(sim.groups, "auto") is None
    assert recording_notice(sim.groups, 4) == (
        "recording the first 4 of 9 swarm and the aggregates of every drone; "
        "recording.drones: all records everyone"
    )
