"""Reading parts and writing designs."""

from .parts import part_from_dict, read_part

__all__ = ["read_part", "part_from_dict"]
