"""fricjam: static packings of frictional disks (GA and Cundall-Strack models) at jamming onset.

The Python interface (``fricjam.pack``, ``validate``, ``contacts``, ``modes``,
``aggregate``, ``open_study`` and the side studies ``finite_size``, ``speed_accuracy``,
``stability_study``, ``soft_modes``) lives in ``fricjam.api`` (docs/api.md) and loads on first
use, so ``import fricjam`` stays fast.
"""

__version__ = "0.1.0"

#: Names of ``fricjam.api`` served from the package.
API = ("pack", "validate", "contacts", "modes", "aggregate", "open_study", "Study",
       "finite_size", "speed_accuracy", "stability_study", "soft_modes")


def __getattr__(name):
    if name in API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'fricjam' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(API))
