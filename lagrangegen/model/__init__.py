from lagrangegen.model.system import Input, Model, Parameter, build_model

__all__ = ["Input", "Model", "Parameter", "build_model"]
