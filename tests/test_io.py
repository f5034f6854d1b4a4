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
