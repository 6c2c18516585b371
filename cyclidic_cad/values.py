"""Immutable value objects: read-only attributes and arrays, memoised derived values, equality.

The geometry objects of the library (:class:`~cyclidic_cad.mesh.QuadMesh`,
:class:`~cyclidic_cad.net.CyclidicNet`, :class:`~cyclidic_cad.patches.PatchSet`,
:class:`~cyclidic_cad.patches.NurbsSurface`, the panel layout, frames and creases) are values:

* their attributes cannot be set or deleted (an :class:`AttributeError` names the class, the
  attribute and the method that returns a changed copy);
* their arrays are read-only copies of what the caller passed in (``writeable=False``; a later
  edit of the caller's array does not reach the object, and the object's arrays cannot be
  written in place);
* derived values are computed on first use from those immutable inputs and kept in a private
  memo (:class:`memo`): a query never sets an attribute, and the arrays it returns are
  read-only too, so nothing derived can go stale;
* ``==`` compares the defining inputs exactly, ``hash`` is consistent with it.

>>> import numpy as np
>>> a = frozen([1.0, 2.0])
>>> a.flags.writeable
False
>>> same((a, 3), (np.array([1.0, 2.0]), 3))
True
"""
from __future__ import annotations

import numpy as np

__all__ = ["frozen", "freeze", "memo", "Immutable", "immutable_dataclass", "init_memo", "same", "digest"]


def frozen(a, dtype=None) -> np.ndarray:
    """A read-only copy of the array-like ``a`` (always a copy: the caller keeps theirs)."""
    out = np.array(a, dtype=dtype)          # np.array copies (numpy 1.24 and 2.x)
    out.setflags(write=False)
    return out


def freeze(value):
    """Make the arrays in a computed value read-only in place: an ``ndarray``, or a tuple/list
    of values (lists become tuples); anything else is returned unchanged."""
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
        return value
    if isinstance(value, (tuple, list)):
        return tuple(freeze(v) for v in value)
    return value


def same(a, b) -> bool:
    """Exact equality of values that may be arrays or (nested) tuples of arrays: equal shapes
    and elements (``nan`` equal to ``nan``), and ``==`` for everything else."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)) or a.shape != b.shape:
            return False
        nan = a.dtype.kind in "fc" and b.dtype.kind in "fc"
        return bool(np.array_equal(a, b, equal_nan=nan))
    if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return bool(a == b)


def digest(value) -> int:
    """A hash consistent with :func:`same`: arrays by shape and bytes (``-0.0`` as ``0.0``, every
    ``nan`` alike, integers as int64, floats as float64), tuples element-wise."""
    if isinstance(value, np.ndarray):
        kind = value.dtype.kind
        if kind in "fc":
            v = np.where(np.isnan(value), np.nan, value).astype(np.complex128 if kind == "c" else np.float64) + 0.0
        elif kind in "iu":
            v = value.astype(np.int64)
        else:
            v = value
        return hash((value.shape, kind in "fc", np.ascontiguousarray(v).tobytes()))
    if isinstance(value, (tuple, list)):
        return hash(tuple(digest(v) for v in value))
    return hash(value)


class memo(property):
    """A derived value computed on first use and kept in the instance's private ``_memo`` dict
    (created at construction), never as an attribute: ``vars(obj)`` does not change, and the
    value's arrays are made read-only (:func:`freeze`).  Only for values that depend on the
    object's immutable inputs alone.  A read-only property (its getter is called from C, so a
    memoised value costs one dict look-up after the first use)."""

    def __init__(self, fn):
        name = fn.__name__

        def get(obj):
            m = obj._memo
            try:
                return m[name]
            except KeyError:
                v = m[name] = freeze(fn(obj))
                return v

        get.__name__ = name
        super().__init__(get, None, None, fn.__doc__)
        self.fn = fn


def _refreeze(state: dict) -> dict:
    # pickle does not keep numpy's writeable flag: make the restored arrays read-only again
    out = {}
    for k, v in state.items():
        if k == "_memo" and isinstance(v, dict):
            out[k] = {mk: freeze(mv) for mk, mv in v.items()}
        else:
            out[k] = freeze(v) if isinstance(v, (np.ndarray, tuple)) else v
    return out


def _immutable_setattr(self, name, value):
    raise AttributeError(f"{type(self).__name__} is immutable: cannot set {name!r}; {self._changed_copy}")


def _immutable_delattr(self, name):
    raise AttributeError(f"{type(self).__name__} is immutable: cannot delete {name!r}; {self._changed_copy}")


class Immutable:
    """Base of the immutable classes: ``__setattr__``/``__delattr__`` raise, :meth:`_set` is
    the constructor's way to fill the instance, pickling restores read-only arrays.

    Subclasses set ``_changed_copy``, the hint the error gives (how to get a changed object).
    """

    _changed_copy = "build a new object instead"
    __setattr__ = _immutable_setattr
    __delattr__ = _immutable_delattr

    def _set(self, **attrs):
        """Set attributes during construction (arrays are stored as given: pass frozen ones)."""
        d = self.__dict__
        d.setdefault("_memo", {})
        d.update(attrs)

    def __setstate__(self, state):
        self.__dict__.update(_refreeze(state))


def immutable_dataclass(changed_copy: str):
    """Class decorator for a ``@dataclass(frozen=True, eq=False)``: the informative
    :class:`AttributeError` of :class:`Immutable` instead of ``FrozenInstanceError``, read-only
    restored arrays after unpickling, and an empty ``_memo`` (the class's ``__post_init__`` must
    call ``init_memo(self)``)."""
    def wrap(cls):
        cls._changed_copy = changed_copy
        cls.__setattr__ = _immutable_setattr
        cls.__delattr__ = _immutable_delattr
        cls.__setstate__ = Immutable.__setstate__
        return cls
    return wrap


def init_memo(obj):
    """Give a frozen dataclass instance its empty private memo (from ``__post_init__``)."""
    obj.__dict__.setdefault("_memo", {})
