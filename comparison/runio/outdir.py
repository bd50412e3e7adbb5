"""Claiming the folder a run writes (the rules of reference_solver/src/io/out_dir.cpp).

`--out DIR` is refused (OutRefused: exit 2, nothing touched) when DIR or DIR.partial
exists and is not a run folder, when DIR.lock is held by another run (flock), or when
the parent cannot be written. Claim(out) takes the lock; prepare() then removes the
previous DIR and DIR.partial (a re-run never leaves a stale DIR beside its DIR.partial)
and creates DIR.partial/snapshots/. The lock is released, and DIR.lock removed, by
release().
"""
import fcntl
import os
import shutil
import stat
from pathlib import Path

RUN_FILES = {"run.json", "run.json.tmp", "history.csv", "breakage.csv", "task.json",
             "task.json.tmp"}
SUBFOLDERS = {"snapshots": (".grains.csv", ".contacts.csv"), "vtk": (".vtp", ".pvd")}


class OutRefused(Exception):
    """`DIR: --out: why` (one line); engines exit with status 2."""


def is_run_folder(d):
    """True when every entry of d is one a run writes (an empty folder qualifies)."""
    d = Path(d)
    try:
        if d.is_symlink() or not d.is_dir():
            return False
        for e in os.scandir(d):
            if e.is_symlink():
                return False
            if e.name in SUBFOLDERS and e.is_dir():
                for f in os.scandir(e.path):
                    if f.is_symlink() or not f.is_file() or \
                            not f.name.endswith(SUBFOLDERS[e.name]):
                        return False
            elif e.name not in RUN_FILES or not e.is_file():
                return False
    except OSError:
        return False
    return True


def check_replaceable(out):
    """Raises OutRefused unless DIR and DIR.partial are absent or run folders."""
    final = Path(str(out).rstrip("/") or "/")
    for d in (final, final.with_name(final.name + ".partial")):
        try:
            st = os.lstat(d)
        except FileNotFoundError:
            continue
        except OSError as e:
            raise OutRefused(f"{d}: --out: {e.strerror}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise OutRefused(f"{d}: --out: exists and is not a folder; refusing to replace it")
        if not is_run_folder(d):
            raise OutRefused(f"{d}: --out: exists and is not a run folder (it holds files no "
                             f"run writes); refusing to replace it")
    return final


class Claim:
    def __init__(self, out):
        text = str(out).rstrip("/")
        if text in ("", ".", "..") or text.endswith(("/.", "/..")):
            raise OutRefused(f"{out}: --out: expected a folder name")
        self.final = check_replaceable(text)
        self.partial = self.final.with_name(self.final.name + ".partial")
        self.lock = self.final.with_name(self.final.name + ".lock")
        self.fd = None
        try:
            self.final.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise OutRefused(f"{self.final.parent}: --out: cannot create the folder "
                             f"({e.strerror})") from None
        self._lock()

    def prepare(self):
        try:
            for d in (self.partial, self.final):
                if d.exists():
                    shutil.rmtree(d)
            (self.partial / "snapshots").mkdir(parents=True)
        except OSError as e:
            self.release()
            raise OutRefused(f"{self.partial}: --out: {e.strerror}") from None

    def _lock(self):
        for _ in range(100):
            try:
                fd = os.open(self.lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as e:
                raise OutRefused(f"{self.lock}: --out: {e.strerror}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise OutRefused(f"{self.final}: --out: another run is writing into it "
                                 f"({self.lock} is held)") from None
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.lock))
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
                self.fd = fd
                return
            os.close(fd)          # unlinked by its previous holder: take the new one
        raise OutRefused(f"{self.lock}: --out: the lock keeps changing")

    def release(self):
        if self.fd is None:
            return
        try:
            os.unlink(self.lock)
        except OSError:
            pass
        os.close(self.fd)
        self.fd = None
