from lagrangegen.derive.equations import Equations, derive
from lagrangegen.derive.formulation import derive_for_code, derive_for_people

__all__ = ["Equations", "derive", "derive_for_code", "derive_for_people"]
