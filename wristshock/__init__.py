"""wristshock: the command line, the end-to-end demo and the HTML report.

The numerical work lives in the top-level packages ``recordings``, ``ident`` and ``predict``;
this package only puts them together for a user.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("wristshock")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"
