"""The library's file formats from Python: models in .npz and JSON, Q-tables."""

import json

import numpy as np
import pytest

import rlcontrol


@pytest.mark.parametrize("extension", ["npz", "json"])
def test_models_round_trip(tmp_path, extension):
    mdp = rlcontrol.systems.build("forest:states=12")
    path = tmp_path / f"forest.{extension}"
    mdp.write(path)
    again = rlcontrol.FiniteMdp.read(path)
    np.testing.assert_array_equal(again.P, mdp.P)
    np.testing.assert_array_equal(again.R, mdp.R)
    assert again.gamma == mdp.gamma
    q = rlcontrol.QIteration().solve(mdp).q
    np.testing.assert_array_equal(rlcontrol.QIteration().solve(again).q, q)
    assert rlcontrol.FiniteMdp.read(str(path), gamma=0.5).gamma == 0.5


def test_an_npz_written_by_numpy(tmp_path, robot):
    path = tmp_path / "robot.npz"
    np.savez(path, P=robot.P, R=robot.R, gamma=0.5, terminal=[0, 5])
    mdp = rlcontrol.FiniteMdp.read(path)
    np.testing.assert_array_equal(rlcontrol.QIteration().solve(mdp).q, rlcontrol.QIteration().solve(robot).q)
    assert list(mdp.terminal) == [0, 5]


def test_writing_never_overwrites(tmp_path, robot):
    path = tmp_path / "robot.json"
    robot.write(path)
    with pytest.raises(rlcontrol.FileError) as error:
        robot.write(path)
    assert isinstance(error.value, OSError)
    assert "not overwritten" in str(error.value)
    forest = rlcontrol.systems.build("forest:states=4")
    forest.write(path, overwrite=True)
    assert rlcontrol.FiniteMdp.read(path) == forest
    assert sorted(p.name for p in tmp_path.iterdir()) == ["robot.json"]


def test_file_errors(tmp_path):
    with pytest.raises(rlcontrol.FileError, match="cannot read"):
        rlcontrol.FiniteMdp.read(tmp_path / "absent.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"states": 1}')
    with pytest.raises(rlcontrol.InvalidInputError, match="bad.json"):
        rlcontrol.FiniteMdp.read(bad)
    with pytest.raises(rlcontrol.InvalidInputError, match="unknown file type"):
        rlcontrol.FiniteMdp.read(tmp_path / "model.txt")
    with pytest.raises(rlcontrol.InvalidInputError, match="give the discount factor"):
        np.savez(tmp_path / "nogamma.npz", P=np.eye(2)[None], R=np.zeros(2))
        rlcontrol.FiniteMdp.read(tmp_path / "nogamma.npz")


@pytest.mark.parametrize("extension", ["npz", "json"])
def test_q_tables_round_trip_bit_for_bit(tmp_path, extension):
    q = rlcontrol.QIteration().solve(rlcontrol.systems.build("random:states=30")).q
    path = tmp_path / f"q.{extension}"
    rlcontrol.write_q_table(q, path)
    again = rlcontrol.read_q_table(path)
    assert again.dtype == np.float64 and again.shape == q.shape
    assert again.tobytes() == q.tobytes()
    if extension == "json":
        assert json.loads(path.read_text())["policy"] == q.argmax(axis=1).tolist()
    else:
        np.testing.assert_array_equal(np.load(path)["Q"], q)
    with pytest.raises(rlcontrol.FileError):
        rlcontrol.write_q_table(q, path)
    rlcontrol.write_q_table(2 * q, path, overwrite=True)
    assert rlcontrol.read_q_table(path).tobytes() == (2 * q).tobytes()


def test_q_table_errors(tmp_path):
    with pytest.raises(rlcontrol.InvalidInputError, match="expected \\(S, A\\)"):
        rlcontrol.write_q_table(np.zeros(3), tmp_path / "q.json")
    with pytest.raises(rlcontrol.InvalidInputError, match="not finite"):
        rlcontrol.write_q_table(np.array([[0.0, np.nan]]), tmp_path / "q.json")
    with pytest.raises(rlcontrol.FileError):
        rlcontrol.read_q_table(tmp_path / "absent.npz")
