"""Where numba keeps its compiled kernels, for installs whose package directory is read-only.

Numba caches a ``cache=True`` kernel beside its source (``__pycache__``) or, when that is not
writable, in the user's cache directory; with neither writable the kernel's decorator raises
("cannot cache function ...: no locator available") and every command fails at import.
:func:`configure` runs once, before numba is first imported (from ``orbits/__init__.py``), and
in that case points ``NUMBA_CACHE_DIR`` at a private temporary directory, saying so in one line
on stderr.  A ``NUMBA_CACHE_DIR`` the user has set is kept while it is writable; an unwritable
one is replaced the same way, with the reason on stderr (numba would otherwise fail inside the
first kernel's compilation).
"""

import os
import sys
import tempfile


def _writable(path):
    """True when files can be created in ``path`` (created if missing)."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return False
    return os.access(path, os.W_OK | os.X_OK)


def _user_cache_dir():
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "numba")


def configure(package_dir, stream=None):
    """Set ``NUMBA_CACHE_DIR`` when neither ``package_dir`` nor the user cache directory is
    writable; return the directory chosen, or None when numba's own choice works."""
    given = os.environ.get("NUMBA_CACHE_DIR")
    if given is not None:
        if _writable(given):
            return None
        why = f"NUMBA_CACHE_DIR={given!r} is not writable"
    elif _writable(os.path.join(package_dir, "__pycache__")) or _writable(_user_cache_dir()):
        return None
    else:
        why = "the package directory and the user cache are not writable"
    fallback = os.path.join(tempfile.gettempdir(), f"l4orbits-numba-{os.getuid()}")
    if not _writable(fallback):
        fallback = tempfile.mkdtemp(prefix="l4orbits-numba-")
    os.environ["NUMBA_CACHE_DIR"] = fallback
    (stream or sys.stderr).write(f"l4orbits: {why}; numba caches compiled kernels in "
                                 f"{fallback}\n")
    return fallback
