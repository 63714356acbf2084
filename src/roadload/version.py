"""The installed roadload's version: the lowest layer, so any module may read it."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("roadload")
except PackageNotFoundError:  # running from a checkout without installing
    __version__ = "0.0.0+unknown"
