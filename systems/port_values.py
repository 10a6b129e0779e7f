"""What every abstract-valued port of the package carries in common.

Drake copies abstract values (``deepcopy``, in Python) whenever it clones a Context or
prepares a state update; the values that cross this package's ports are never changed
after construction, so a copy may be the value itself.
"""
from __future__ import annotations


class SharedWhenCopied:
    """Mixin for values that are never changed after construction.

    Drake copies abstract values (deepcopy, in Python) whenever it clones a Context or
    prepares a state update; for these immutable values a copy may be the value itself,
    which keeps per-frame updates cheap. Their numpy arrays must not be written to.
    """

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self
