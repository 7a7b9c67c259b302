from lagrangegen.spec.schema import Spec, load_spec

__all__ = ["Spec", "load_spec"]
