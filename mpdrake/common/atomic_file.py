"""Saving a file the way an editor does: atomically, through symlinks, with the mode a user
expects, refusing what must not be replaced. Used by ``files.write_versioned``.

The new content goes to a temporary file beside the target (created 0666 so that the umask
applies), is flushed and fsynced, and replaces the target by a rename only when complete: a
failed save leaves what was there. A symlink's target is replaced (the link stays), an
overwritten file keeps its mode, and a file the caller may not write is refused with
PermissionError rather than replaced (a rename needs only the directory to be writable).
"""

from __future__ import annotations

import os
import secrets
import stat
from pathlib import Path


def quoted(path: str) -> str:
    """A path as the user gave it, quoted for a message."""
    return f"'{path}'"


def write_target(given: str, kind: str) -> tuple[Path, int | None]:
    """The file a save to ``given`` replaces (a symlink's target) and the mode to keep
    (None: a new file); refuses what must not be replaced."""
    cannot = f"cannot save {kind} to {quoted(given)}"
    if given.endswith(os.sep) or (os.altsep and given.endswith(os.altsep)):
        if os.path.isdir(given):
            raise IsADirectoryError(f"{cannot}: it is a directory")
        raise ValueError(f"{cannot}: a path ending in {given[-1]!r} names a directory, "
                         f"not a file")
    link = os.path.islink(given)
    target = Path(os.path.realpath(given)) if link else Path(given)
    through = f" (the target of the symlink, {quoted(str(target))})" if link else ""
    try:
        st = os.stat(target)
    except FileNotFoundError:
        return target, None
    except NotADirectoryError:  # a parent is a file: name it, not the path below it
        blocker = next(p for p in target.parents if p.exists())
        raise NotADirectoryError(f"{cannot}: {quoted(str(blocker))} is not a directory") from None
    except OSError as err:  # a symlink loop, a name too long, ...
        raise type(err)(f"{cannot}: {err.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(f"{cannot}: it is a directory{through}")
    if not stat.S_ISREG(st.st_mode):
        # Renaming over a device or a pipe (say /dev/null) would replace the node itself.
        raise ValueError(f"{cannot}: it is not a regular file{through}")
    # A rename needs only the directory to be writable, so the file's own permission must be
    # checked here; root may write anything, as with any other program.
    effective = os.access in os.supports_effective_ids
    if not os.access(target, os.W_OK, effective_ids=effective):
        raise PermissionError(f"{cannot}: the file{through} is read-only (mode "
                              f"{stat.filemode(st.st_mode)}); make it writable (chmod u+w) "
                              f"or save to another path")
    return target, stat.S_IMODE(st.st_mode)


def replace_atomically(target: Path, data: bytes, mode: int | None, cannot: str) -> None:
    folder = target.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise NotADirectoryError(f"{cannot}: {quoted(str(folder))} is not a directory") from None
    except OSError as err:
        raise type(err)(f"{cannot}: cannot create the directory {quoted(str(folder))} "
                        f"({err.strerror})") from None
    fd, tmp = _create_temporary(target, cannot)
    try:
        with os.fdopen(fd, "wb") as f:
            if mode is not None:
                os.fchmod(f.fileno(), mode)
            f.write(data)
            f.flush()
            # Without this a crash shortly after the rename can leave an empty file on
            # filesystems that reorder data and metadata writes (ext4 delayed allocation).
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    _fsync_directory(folder)


def _create_temporary(target: Path, cannot: str) -> tuple[int, str]:
    """A new file beside ``target``, created with mode 0666 so that the kernel applies the
    umask (``tempfile.mkstemp`` creates 0600 files, and reading the umask means setting it)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        tmp = str(target.parent / f".{target.name}.{secrets.token_hex(4)}.tmp")
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
        except PermissionError:
            raise PermissionError(f"{cannot}: the directory {quoted(str(target.parent))} is not "
                                  f"writable") from None
        except OSError as err:
            raise type(err)(f"{cannot}: {err.strerror}") from None
    raise FileExistsError(f"{cannot}: no free temporary name in {quoted(str(target.parent))}")


def _fsync_directory(folder: Path) -> None:
    # Makes the rename itself durable; not possible everywhere (some filesystems, Windows),
    # and the file is complete either way.
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


__all__ = ["write_target", "replace_atomically", "quoted"]
