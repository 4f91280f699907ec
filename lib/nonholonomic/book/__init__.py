"""What the book's notebooks share beyond the library proper: the checks cell's guard on defaults."""

from .checks import DefaultChanged, require_defaults

__all__ = ["DefaultChanged", "require_defaults"]
