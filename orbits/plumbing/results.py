"""The result protocol shared by every result object of the package.

* :func:`jsonable` turns results, arrays, numpy scalars and complex numbers into plain JSON
  types; NaN and infinities (a value not reached, an estimate without a bound) become ``None``,
  so ``json.dumps(..., allow_nan=False)`` always succeeds.  It is the only place that does so.
* :class:`Result` is the mixin of the frozen result dataclasses: ``to_dict()`` is
  ``jsonable`` of the fields, ``from_dict()`` rebuilds the result from that data (also after a
  JSON round trip), and :func:`results_equal` / :func:`result_differences` compare results
  field by field (arrays bit for bit, NaN equal to NaN).
* :func:`csv_text` formats a table with ``#`` provenance lines, the one CSV writer.
* :func:`issue_warnings` issues a result's warning strings with :func:`warnings.warn` under a
  package category, so a library user sees them as well as finding them on the result.
"""

import csv
import dataclasses
import functools
import io
import math
import numbers
import types
import typing
import warnings

import numpy as np

from .errors import InputError

#: ``dataclasses.field`` metadata key: the numpy dtype :meth:`Result.from_dict` rebuilds an
#: array field with (default float64; a complex dtype reads ``[re, im]`` pairs).
DTYPE = "dtype"
#: Metadata key: the number of axes of an array field that is real for some results and
#: complex for others; the data is complex when it has one axis more, of length 2.
NDIM = "ndim"
#: Metadata key: the kind of a field (a type such as ``float``, ``tuple[float, ...]``, a
#: :class:`Result` subclass) where its annotation does not tell it.
KIND = "kind"


def jsonable(obj):
    """Plain JSON types: results and dataclasses to dicts, arrays to lists, numpy scalars to
    Python, complex numbers to ``[re, im]``, non-finite floats to ``None``."""
    if isinstance(obj, Result):
        return obj.to_dict()
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(key): jsonable(val) for key, val in obj.items()}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [jsonable(val) for val in obj]
    if isinstance(obj, (complex, np.complexfloating)):
        return [jsonable(obj.real), jsonable(obj.imag)]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (numbers.Integral, np.integer)):
        return int(obj)
    if isinstance(obj, (numbers.Real, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.void):  # a row of a structured array
        return {name: jsonable(obj[name]) for name in obj.dtype.names}
    return obj


def array_field(dtype=float, ndim=None, **kwargs):
    """A dataclass field holding an array that :meth:`Result.from_dict` rebuilds with ``dtype``
    (e.g. ``complex``, ``np.int64``), or, with ``dtype=None`` and ``ndim``, as real or complex
    depending on the data (see :data:`NDIM`).  Other keywords go to ``dataclasses.field``."""
    meta = {NDIM: ndim} if dtype is None else {DTYPE: np.dtype(dtype)}
    return dataclasses.field(metadata={**kwargs.pop("metadata", {}), **meta}, **kwargs)


class Result:
    """Mixin of the package's frozen result dataclasses.

    ``to_dict()`` gives every field as JSON-safe data (see :func:`jsonable`); subclasses with
    derived quantities worth reporting extend it.  ``from_dict()`` is its inverse: for every
    result ``r``, ``results_equal(type(r).from_dict(json.loads(json.dumps(r.to_dict()))), r)``.
    Subclasses that can be drawn define ``plot(ax=None)`` returning the matplotlib Axes (or
    array of Axes) they drew on.

    Rebuilding a field from its JSON value, by its kind (the field's :data:`KIND` metadata, or
    else its annotation):

    * ``np.ndarray``: a float64 array, or the :data:`DTYPE` of the field's metadata (complex
      from ``[re, im]`` pairs on the last axis; see also :data:`NDIM` and :func:`array_field`);
    * ``float``, ``complex``, ``int``, ``bool``, ``str``: that type;
    * ``tuple[X, ...]`` (or ``tuple[X, Y]``): a tuple of items of kind X; a bare ``tuple``
      keeps its items as JSON gave them;
    * a :class:`Result` subclass: its own ``from_dict``;
    * ``X | None``: None stays None, anything else is of kind X;
    * anything else (``dict``, ``object``): the JSON value itself.

    Missing values: :func:`jsonable` writes NaN and infinities as ``None``.  In a ``float``
    field, a float array or a complex number, ``None`` is read back as NaN (so an infinity
    comes back as NaN); in a field annotated ``X | None`` it is read back as ``None``, the
    field's own "no value" (so such a field should never hold NaN).  Keys of the data that are
    not init fields (derived quantities a ``to_dict`` adds) are ignored, and fields absent
    from the data (``repr=False``) keep their defaults; a subclass whose ``repr=False`` field
    has no default overrides ``from_dict``.

    ``warnings`` (a tuple of str) is on every result: a dataclass field where the code that
    makes the result produces warnings (declare it with a default, ``warnings: tuple = ()``,
    as this class attribute would otherwise become its default), else this empty class
    attribute, which is not a field and so not in ``to_dict()``.
    """

    warnings = ()

    def to_dict(self):
        """The fields as JSON-safe data (non-finite numbers become ``None``)."""
        return {f.name: jsonable(getattr(self, f.name)) for f in dataclasses.fields(self)
                if f.repr}

    @classmethod
    def from_dict(cls, data):
        """The result rebuilt from :meth:`to_dict` output (also after a JSON round trip).

        Raises
        ------
        InputError
            If ``data`` lacks a field without a default.
        """
        required = [f.name for f in dataclasses.fields(cls) if f.init and f.name not in data
                    and f.default is dataclasses.MISSING
                    and f.default_factory is dataclasses.MISSING]
        if required:
            raise InputError(f"{cls.__name__}.from_dict: the data lacks {', '.join(required)}")
        return cls(**cls.fields_from_dict(data))

    @classmethod
    def fields_from_dict(cls, data):
        """The init fields present in ``data``, each rebuilt by its kind (see the class
        docstring): the keyword arguments of ``cls`` for :meth:`from_dict` and its overrides
        (which add the fields JSON does not hold)."""
        hints = _type_hints(cls)
        return {f.name: _decode(f.metadata.get(KIND, hints.get(f.name, object)),
                                data[f.name], f.metadata)
                for f in dataclasses.fields(cls) if f.init and f.name in data}


@functools.cache
def _type_hints(cls):
    return typing.get_type_hints(cls)


_NO_METADATA = types.MappingProxyType({})


def _decode(kind, value, metadata=_NO_METADATA):
    """A field's value of ``kind`` from its JSON data (rules in :class:`Result`)."""
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        options = [arg for arg in args if arg is not type(None)]
        return _decode(options[0], value, metadata) if len(options) == 1 else value
    if kind is np.ndarray:
        return _array(value, metadata.get(DTYPE, np.dtype(float)), metadata.get(NDIM))
    if kind is float:
        return math.nan if value is None else float(value)
    if kind is complex:
        re, im = (math.nan, math.nan) if value is None else value
        return complex(math.nan if re is None else re, math.nan if im is None else im)
    if kind in (int, bool, str):
        return value if value is None else kind(value)
    if kind is tuple or origin is tuple:
        if not args:
            return tuple(value)
        items = args[:1] * len(value) if len(args) == 2 and args[1] is Ellipsis else args
        return tuple(_decode(item, val) for item, val in zip(items, value, strict=True))
    if isinstance(kind, type) and issubclass(kind, Result):
        return kind.from_dict(value)
    return value


def _array(value, dtype, ndim=None):
    """An array from nested lists (None -> NaN); complex from ``[re, im]`` pairs."""
    if ndim is not None:  # real or complex: complex data has one more axis, of [re, im]
        pairs = np.array(value, dtype=float)
        dtype = np.dtype(complex if pairs.ndim == ndim + 1 and pairs.shape[-1] == 2 else float)
    if dtype.kind != "c":
        return np.array(value, dtype=dtype)
    pairs = np.array(value, dtype=float)
    if pairs.size == 0:
        return np.empty(pairs.shape, dtype=dtype)
    out = np.empty(pairs.shape[:-1], dtype=dtype)
    # the parts are set one by one: re + 1j * im would turn a NaN imaginary part into a NaN
    # real part too
    out.real, out.imag = pairs[..., 0], pairs[..., 1]
    return out


def result_differences(a, b, path=""):
    """The paths (e.g. ``'true_orbit.monodromy'``) at which two results, or two values, differ.

    Results and dataclasses must be of the same class and are compared over their fields with
    ``compare=True``; arrays must agree in dtype, shape and every bit (any NaN equals any NaN,
    0.0 differs from -0.0); floats likewise; a numpy scalar equals the Python number of the
    same value and kind (bool, integer, real, complex); tuples and lists, and dicts, item by
    item.
    """
    name = path or "value"
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        if type(a) is not type(b):
            return [f"{name} (class {type(a).__name__} != {type(b).__name__})"]
        return [diff for f in dataclasses.fields(a) if f.compare
                for diff in result_differences(getattr(a, f.name), getattr(b, f.name),
                                               f"{path}.{f.name}" if path else f.name)]
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return [] if _same_array(a, b) else [name]
    if isinstance(a, (tuple, list)) or isinstance(b, (tuple, list)):
        if type(a) is not type(b) or len(a) != len(b):
            return [name]
        return [diff for k, (x, y) in enumerate(zip(a, b))
                for diff in result_differences(x, y, f"{name}[{k}]")]
    if isinstance(a, dict) or isinstance(b, dict):
        if not (isinstance(a, dict) and isinstance(b, dict)) or a.keys() != b.keys():
            return [name]
        return [diff for key in a for diff in result_differences(a[key], b[key],
                                                                 f"{name}[{key!r}]")]
    kind_a, kind_b = _scalar_kind(a), _scalar_kind(b)
    if kind_a != kind_b:
        return [name]
    if kind_a in ("real", "complex"):
        dtype = float if kind_a == "real" else complex
        same = _same_array(np.asarray(a, dtype=dtype), np.asarray(b, dtype=dtype))
    else:
        try:
            same = a is b or bool(a == b)
        except ValueError:  # an object whose == is elementwise
            same = False
    return [] if same else [name]


def results_equal(a, b):
    """True when :func:`result_differences` finds no difference."""
    return not result_differences(a, b)


def _scalar_kind(value):
    if isinstance(value, (bool, np.bool_)):
        return "bool"
    if isinstance(value, (numbers.Integral, np.integer)):
        return "integer"
    if isinstance(value, (numbers.Real, np.floating)):
        return "real"
    if isinstance(value, (numbers.Complex, np.complexfloating)):
        return "complex"
    return type(value)


def _same_array(a, b):
    """Same dtype, shape and bits, with every NaN alike."""
    if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)):
        return False
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind not in "fc":
        return bool(np.array_equal(a, b))
    bits = []
    for x in (a, b):
        x = np.array(x, ndmin=1, order="C")  # a C-ordered copy whose NaNs can be made alike
        parts = x.view(x.real.dtype) if x.dtype.kind == "c" else x
        parts[np.isnan(parts)] = np.nan
        bits.append(parts.tobytes())
    return bits[0] == bits[1]


def format_value(value):
    """One CSV cell: ``repr`` for floats (round-trip exact, 'nan' for missing), ``str`` else."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (numbers.Integral, np.integer)):
        return str(int(value))
    if isinstance(value, (numbers.Real, np.floating)):
        return repr(float(value))
    return str(value)


def csv_text(header, columns, rows):
    """A CSV table: the ``#`` lines of ``header``, the column line, one line per row.

    Parameters
    ----------
    header : list of str
        Provenance lines, each starting with ``#`` (see
        :func:`orbits.plumbing.files.provenance_header`).
    columns : sequence of str
    rows : iterable
        Each a sequence of values in column order or a mapping from column to value.
        Floats are written with ``repr``; text with commas or quotes is quoted by :mod:`csv`.
    """
    buf = io.StringIO()
    for line in header:
        buf.write(line + "\n")
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        values = [row[name] for name in columns] if hasattr(row, "keys") else row
        writer.writerow([format_value(value) for value in values])
    return buf.getvalue()


def read_csv(path):
    """The column names and the rows (lists of str) of a CSV written by :func:`csv_text`,
    without its ``#`` lines."""
    with open(path, newline="") as fh:
        records = list(csv.reader(line for line in fh if not line.startswith("#")))
    return records[0], records[1:]


def issue_warnings(messages, category, stacklevel=3):
    """Issue each message with :func:`warnings.warn` under ``category`` (a package warning
    class, see :mod:`orbits.plumbing.errors`)."""
    for message in messages:
        warnings.warn(message, category, stacklevel=stacklevel)
