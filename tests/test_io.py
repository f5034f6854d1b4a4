import pytest

from curveguard._io import atomic_open


def test_an_interrupted_write_leaves_the_old_file_whole(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_open(target) as fh:
        fh.write("half of the new")
        raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]  # no temporary file left behind
    with atomic_open(target) as fh:
        fh.write("new")
    assert target.read_text() == "new"


def test_written_files_get_ordinary_permissions(tmp_path):
    import os

    target = tmp_path / "result.json"
    with atomic_open(target) as fh:
        fh.write("{}")
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask


def _run(folder, files: dict[str, str]) -> dict:
    for name, text in files.items():
        folder.stage(name).write_text(text)
    return folder.commit()


def test_an_output_folder_lands_a_run_whole_and_drops_an_earlier_runs_leftovers(tmp_path):
    from curveguard._io import OutputFolder

    out = tmp_path / "out"
    with OutputFolder(out, owned=("a.csv", "b.csv", "c.mp4")) as folder:
        _run(folder, {"a.csv": "run 1", "b.csv": "run 1", "c.mp4": "run 1"})
    with pytest.raises(KeyboardInterrupt), OutputFolder(out, owned=("a.csv", "b.csv", "c.mp4")) as folder:
        folder.stage("a.csv").write_text("run 2, half")
        raise KeyboardInterrupt
    assert {p.name: p.read_text() for p in out.iterdir() if not p.name.startswith(".")} == {
        "a.csv": "run 1", "b.csv": "run 1", "c.mp4": "run 1"
    }  # fmt: skip
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [".curveguard.lock"]
    with OutputFolder(out, owned=("a.csv", "b.csv", "c.mp4")) as folder:  # run 3 writes no c.mp4
        done = _run(folder, {"a.csv": "run 3", "b.csv": "run 3"})
    assert sorted(done) == ["a.csv", "b.csv"]
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["a.csv", "b.csv"]
    assert (out / "a.csv").read_text() == "run 3"


def test_a_folder_in_use_is_refused_in_one_line(tmp_path):
    from curveguard._io import OutputFolder
    from curveguard.errors import OutputError

    in_use = r"in use by another curveguard run \(pid \d+\)"
    with OutputFolder(tmp_path / "out"), pytest.raises(OutputError, match=in_use):
        OutputFolder(tmp_path / "out").__enter__()
    with OutputFolder(tmp_path / "out"):  # released when the first run ends
        pass


def test_an_unusable_output_folder_is_refused_before_any_work(tmp_path):
    from curveguard._io import OutputFolder
    from curveguard.errors import OutputError

    (tmp_path / "a_file").write_text("x")
    with pytest.raises(OutputError, match="is a file, not a folder"), OutputFolder(tmp_path / "a_file"):
        pass
    with pytest.raises(OutputError, match="cannot write in"), OutputFolder(tmp_path / "a_file" / "sub"):
        pass
    with pytest.raises(OutputError, match="cannot write in"), OutputFolder("/proc/curveguard-out"):
        pass


def test_an_output_never_replaces_an_input_and_a_failed_run_leaves_no_folder(tmp_path):
    from curveguard._io import OutputFolder
    from curveguard.errors import OutputError

    trace = tmp_path / "good.csv"
    trace.write_text("time,lat,lon")
    replace = pytest.raises(OutputError, match="would replace the input")
    with replace, OutputFolder(tmp_path, owned=("good.csv",), protect=(trace,)):
        pass
    assert trace.read_text() == "time,lat,lon"
    with OutputFolder(tmp_path):  # the refused run let go of its lock
        pass
    with pytest.raises(RuntimeError), OutputFolder(tmp_path / "new") as folder:
        folder.stage("x.csv").write_text("half")
        raise RuntimeError("failed")
    assert not (tmp_path / "new").exists()


def test_staged_folders_replace_the_old_ones_whole(tmp_path):
    from curveguard._io import OutputFolder

    with OutputFolder(tmp_path) as folder:
        (folder.stage("ride", directory=True) / "video.mp4").write_text("1")
        folder.commit()
    with OutputFolder(tmp_path) as folder:
        (folder.stage("ride", directory=True) / "gps.gpx").write_text("2")
        folder.commit()
    assert sorted(p.name for p in (tmp_path / "ride").iterdir()) == ["gps.gpx"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [".curveguard.lock", "ride"]
