"""The toolkit's version, in one place: the facade and the library report both read it."""

__all__ = ["__version__"]

__version__ = "0.1.0"
