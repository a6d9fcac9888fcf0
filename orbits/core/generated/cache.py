"""On-disk cache of the object code of generated kernels.

Directory: ``$NUMBA_CACHE_DIR/l4orbits-generated`` when ``NUMBA_CACHE_DIR`` is set (numba's
convention; the package points it at a private temporary directory when nothing else is
writable, :mod:`orbits.plumbing.numba_cache`), else ``l4orbits-generated`` under the user cache
(``$XDG_CACHE_HOME`` or ``~/.cache``), else the same fallback as numba's.  One file per key,
``<key>.o``, written atomically (a temporary file in the same directory, then ``os.replace``),
so concurrent processes never read a partial object.  An unreadable or absent file is a miss.
"""

import hashlib
import os
import tempfile

from orbits.plumbing.numba_cache import _user_cache_dir, _writable

_SUBDIR = "l4orbits-generated"


def directory():
    """The cache directory (created), or None when none is writable."""
    given = os.environ.get("NUMBA_CACHE_DIR")
    candidates = [given] if given else []
    candidates.append(os.path.dirname(_user_cache_dir()))  # the user cache (numba's parent)
    candidates.append(os.path.join(tempfile.gettempdir(), f"l4orbits-numba-{os.getuid()}"))
    for base in candidates:
        path = os.path.join(base, _SUBDIR)
        if _writable(path):
            return path
    return None


def digest(*parts):
    """A hex key for the parts (their reprs, in order)."""
    return hashlib.sha256(repr(parts).encode()).hexdigest()


def load(key):
    """The object code cached under ``key``, or None."""
    path = directory()
    if path is None:
        return None
    try:
        with open(os.path.join(path, key + ".o"), "rb") as f:
            return f.read()
    except OSError:
        return None


def store(key, data):
    """Write ``data`` under ``key`` atomically; the file's path, or None when not writable."""
    path = directory()
    if path is None:
        return None
    target = os.path.join(path, key + ".o")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=path)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, target)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        return None
    return target
