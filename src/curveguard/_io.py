"""Atomic output: a file is written to a temporary file beside the target, then renamed over it;
a run's set of outputs goes through an :class:`OutputFolder` (checked, locked, committed at once).

An interrupted run therefore never leaves a half-written file under the final name, nor a folder
that mixes two runs' outputs.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
import signal
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from curveguard.errors import OutputError


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """A temporary path in the target's folder; renamed onto ``target`` if the block succeeds."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp" + target.suffix, dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp makes it private; a result file is not
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


@contextlib.contextmanager
def atomic_open(target: str | Path, mode: str = "w", encoding: str | None = "utf-8") -> Iterator[IO[str]]:
    """Open a temporary file for writing text; it replaces ``target`` when the block succeeds."""
    with atomic_path(target) as tmp, open(tmp, mode, encoding=encoding) as fh:
        yield fh
        fh.flush()
        os.fsync(fh.fileno())


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


LOCK_NAME = ".curveguard.lock"
"""The lock file an :class:`OutputFolder` holds for the length of a run (kept afterwards: removing a
lock file others may have opened would let two runs hold "the" lock at once)."""


class OutputFolder:
    """A folder one run writes a set of files (and folders) into, so that it always holds one run's
    complete outputs.

    Entering it checks the folder before any work (it is a folder, or can be made one, and can be
    written in) and takes an exclusive lock, so that a second run into the same folder is refused
    in one line. :meth:`stage` gives a hidden temporary path for each output; :meth:`commit`
    renames every staged output onto its name at once (SIGINT and SIGTERM held off meanwhile) and
    removes the ``owned`` names this run did not write, which an earlier run's would otherwise mix
    with. Leaving the block by an error or an interrupt removes what was staged and changes nothing
    under the final names (and a folder it made, empty). ``protect``: input files no output may
    replace.

    The lock is POSIX ``flock``: it is released when the process ends, however it ends.
    """

    def __init__(self, path: str | Path, owned: tuple[str, ...] = (), protect: tuple[Path, ...] = ()) -> None:
        self.path = Path(path)
        self.owned = owned
        self._protect = {_same_file_key(p) for p in protect if Path(p).exists()}
        self._staged: dict[str, Path] = {}
        self._lock_fd: int | None = None
        self._created = self._committed = False

    def __enter__(self) -> OutputFolder:
        if self.path.exists() and not self.path.is_dir():
            raise OutputError(f"{self.path} is a file, not a folder: give --out a folder")
        self._created = not self.path.exists()
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise OutputError(f"cannot write in {self.path}: {exc.strerror or exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise OutputError(
                f"{self.path} is in use by another curveguard run (pid {holder}); wait for it or "
                "give another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._lock_fd = fd
        try:
            for name in self.owned:
                self.check_name(name)
        except OutputError:
            self.__exit__(None, None, None)  # not entered: release the lock here
            raise
        return self

    def check_name(self, name: str) -> Path:
        """The final path of output ``name``; refused where it would replace a protected input."""
        target = self.path / name
        if target.exists() and _same_file_key(target) in self._protect:
            raise OutputError(
                f"writing {name} in {self.path} would replace the input {target}; give another --out"
            )
        return target

    def stage(self, name: str, directory: bool = False) -> Path:
        """A hidden temporary path for output ``name``: a new empty folder, or a file's name not
        yet written (the lock keeps it this run's); what is never written there is not committed."""
        target = self.check_name(name)
        if name in self._staged:
            return self._staged[name]
        if directory:
            tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=self.path))
        else:
            fd, tmp_s = tempfile.mkstemp(
                prefix=f".{target.name}.", suffix=".tmp" + target.suffix, dir=self.path
            )
            os.close(fd)
            tmp = Path(tmp_s)
            tmp.unlink()  # a reserved name: the writer makes the file, with the usual permissions
        self._staged[name] = tmp
        return tmp

    def commit(self) -> dict[str, Path]:
        """Move every staged output onto its name (those staged but never written are dropped) and
        remove the owned names not staged; returns the final paths."""
        held = {signal.SIGINT, signal.SIGTERM}
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, held)
        done: dict[str, Path] = {}
        try:
            for name, tmp in self._staged.items():
                target = self.path / name
                if not tmp.exists():
                    continue  # staged, never written
                if tmp.is_dir() and target.is_dir():
                    old = Path(tempfile.mkdtemp(prefix=f".{name}.old.", dir=self.path))
                    os.replace(target, old / name)
                    os.replace(tmp, target)
                    shutil.rmtree(old, ignore_errors=True)
                else:
                    os.replace(tmp, target)
                done[name] = target
                self._committed = True
            for name in self.owned:
                if name not in done and (self.path / name).is_file():
                    (self.path / name).unlink()
            self._staged.clear()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        return done

    def discard(self) -> None:
        """Remove what was staged and not committed."""
        for tmp in self._staged.values():
            if tmp.is_dir():
                shutil.rmtree(tmp, ignore_errors=True)
            elif tmp.exists():
                tmp.unlink()
        self._staged.clear()

    def __exit__(self, *exc: object) -> None:
        self.discard()
        if self._lock_fd is None:
            return
        if self._created and not self._committed:  # a folder this run made and left empty goes
            (self.path / LOCK_NAME).unlink(missing_ok=True)
            with contextlib.suppress(OSError):
                self.path.rmdir()
        os.close(self._lock_fd)  # releases the flock
        self._lock_fd = None


def _same_file_key(path: str | Path) -> tuple[int, int]:
    st = os.stat(path)
    return st.st_dev, st.st_ino
