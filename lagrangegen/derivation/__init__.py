from lagrangegen.derivation.equations import Equations, derive
from lagrangegen.derivation.formulation import derive_for_code, derive_for_people

__all__ = ["Equations", "derive", "derive_for_code", "derive_for_people"]
