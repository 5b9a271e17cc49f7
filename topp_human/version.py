"""The package's version, on the lowest floor so that any module can read it at its top."""

__version__ = "0.1.0"
