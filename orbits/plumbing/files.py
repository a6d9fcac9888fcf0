"""Generated files: atomic writes and ``#`` provenance headers.

Every table and plot the package writes goes through :func:`atomic_write_bytes` (or
:func:`atomic_write_text`): the content goes to a temporary file in the target directory, is
flushed to disk and moved into place with ``os.replace``, so an interrupted run never leaves a
half-written file at the target path (an existing file stays as it was).  Files that belong
together go through :func:`atomic_write_group`: every temporary file is written first and the
renames follow together at the end.
"""

import importlib.metadata
import os
import signal
import tempfile


def package_version():
    """Installed version of ``l4orbits`` ('unknown' when running from an uninstalled tree)."""
    try:
        return importlib.metadata.version("l4orbits")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _block_ctrl_c():
    """Defer SIGINT (restored by :func:`_restore`): the few statements between the creation
    of a temporary file and the record of its name must not be cut by a KeyboardInterrupt,
    which would leave the file behind."""
    if hasattr(signal, "pthread_sigmask"):
        return signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    return None


def _restore(mask):
    if mask is not None:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _write_temporary(path, data, pending):
    """Write ``data`` to a new ``.tmp-*`` file beside ``path`` (same directory, so that the
    rename stays on one file system), flushed to disk, its name appended with ``path`` to
    ``pending`` as soon as it exists, so that whoever catches an interruption can remove it.
    The file gets the mode a plain open() would give."""
    mask = _block_ctrl_c()
    try:
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=os.path.splitext(path)[1],
                                   dir=os.path.dirname(os.path.abspath(path)))
        pending.append((tmp, path))
    finally:
        _restore(mask)  # a Ctrl-C that came meanwhile is raised here, the name recorded
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    # mkstemp makes the file private (0600)
    os.chmod(tmp, 0o666 & ~_umask())


def _remove(tmp):
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def atomic_write_bytes(path, data):
    """Write ``data`` (bytes) to ``path`` atomically and return the path as a str.

    The temporary file (``.tmp-*`` in the target directory) is removed again if anything
    fails or interrupts the write before the rename.
    """
    return atomic_write_group({path: data})[0]


def atomic_write_group(texts):
    """Write several files as a group: all temporary files first, then the renames.

    A failure or interruption (Ctrl-C included) while any content is written leaves every
    target as it was and removes the temporary files: Ctrl-C is deferred from the creation of
    each temporary file to the record of its name, so an interruption at any point knows what
    to remove.  Only the renames at the end, one ``os.replace`` per file, are not one atomic
    step: an interruption between two of them (a brief window, after all the writing) would
    leave the targets renamed before it new and the others old; each file is still whole.
    SIGKILL cannot clean up: it may leave ``.tmp-*`` files, never a partial target.

    Parameters
    ----------
    texts : dict
        ``{path: content}``, renamed in this order; a content is text (written as UTF-8) or
        bytes (a figure, say).

    Returns
    -------
    tuple of str
        The paths written, in the order given.
    """
    items = [(os.fspath(path), text if isinstance(text, bytes) else text.encode("utf-8"))
             for path, text in texts.items()]
    pending = []  # (temporary, target) not yet renamed
    try:
        for path, data in items:
            _write_temporary(path, data, pending)
        while pending:
            tmp, path = pending[0]
            os.replace(tmp, path)
            pending.pop(0)
    except BaseException:
        for tmp, _ in pending:
            _remove(tmp)
        raise
    return tuple(path for path, _ in items)


def atomic_write_text(path, text):
    """Write ``text`` (UTF-8, newlines as given) to ``path`` atomically; see
    :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def provenance_header(title, command, parameters, extra=()):
    """``#`` comment lines: package version and title, command, parameters, extra lines.

    Parameters
    ----------
    title : str
        What the file holds (and which module wrote it).
    command : str
        The command line or function call that produced it.
    parameters : dict
        Written as ``key=value`` pairs.
    extra : iterable of str
        Further lines (frame, units, column meanings, ...).

    Returns
    -------
    list of str
        Lines without trailing newlines, each starting with ``#``.
    """
    params = ", ".join(f"{k}={v}" for k, v in parameters.items())
    lines = [f"l4orbits {package_version()} {title}", f"command: {command}",
             f"parameters: {params}", *extra]
    return ["# " + line.replace("\n", " ") for line in lines]
