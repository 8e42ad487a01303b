"""railvib: vibration of railway vehicles with a flexible carbody and suspended under-floor equipment."""

from railvib.errors import AnalysisError, ModelError, RailvibError, SpecError

__version__ = "0.1.0"

__all__ = ["AnalysisError", "ModelError", "RailvibError", "SpecError", "__version__"]
