from lagrangegen.derive.equations import Equations, derive

__all__ = ["Equations", "derive"]
